// `--record FILE`: appends every PlanPath / PlanPaths request with its
// arrival time to FILE as length-delimited dpnav.v1.RecordedRequest messages
// (varint length, then the message), the input of the load tester's replay.
// Each record is written whole and flushed to the kernel, so a crash loses
// at most the record being written and readers never see half of one
// (a reader should stop at a truncated final record).
//
// Thread-safe: records are serialized outside the lock and appended under it.
#ifndef DPNAV_SERVER_REQUEST_RECORDER_H_
#define DPNAV_SERVER_REQUEST_RECORDER_H_

#include <cstdint>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav::server {

class RequestRecorder {
 public:
  static absl::StatusOr<std::unique_ptr<RequestRecorder>> Open(const std::string& path);
  ~RequestRecorder();

  void Record(const v1::PlanPathRequest& request, absl::Time arrival);
  void Record(const v1::PlanPathsRequest& request, absl::Time arrival);
  uint64_t records() const;

 private:
  explicit RequestRecorder(int fd) : fd_(fd) {}
  void Append(const std::string& message);

  mutable absl::Mutex mu_;
  int fd_ ABSL_GUARDED_BY(mu_);
  uint64_t records_ ABSL_GUARDED_BY(mu_) = 0;
  bool failed_ ABSL_GUARDED_BY(mu_) = false;
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_REQUEST_RECORDER_H_
