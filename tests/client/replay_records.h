// The load tester's replay files, read and written by the tests on their
// own (protobuf's length-delimited stream of RecordedRequest), not through
// the load tester's code. Plain functions: thread-safe.
#ifndef DPNAV_TESTS_CLIENT_REPLAY_RECORDS_H_
#define DPNAV_TESTS_CLIENT_REPLAY_RECORDS_H_

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "dpnav/v1/record.pb.h"
#include "google/protobuf/io/zero_copy_stream_impl.h"
#include "google/protobuf/util/delimited_message_util.h"

namespace dpnav::testing {

// Every record up to the end of the file or the first that does not parse.
inline std::vector<v1::RecordedRequest> ReadRecords(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  google::protobuf::io::IstreamInputStream stream(&in);
  std::vector<v1::RecordedRequest> out;
  for (;;) {
    v1::RecordedRequest r;
    bool clean_eof = false;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&r, &stream, &clean_eof)) break;
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_CLIENT_REPLAY_RECORDS_H_
