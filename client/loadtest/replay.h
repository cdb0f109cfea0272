// Replay files for dpnav-loadtest: a sequence of length-delimited
// dpnav.v1.RecordedRequest messages (varint size, then the bytes), the format
// the server's `--record` writes. `dpnav-loadtest synth` adds header records
// that carry a map (RecordedRequest.register_map, no request): `run`
// registers each header's map first and sends every later request whose
// map_id is empty to the id the server returned for the latest header.
//
// Plain functions and values: thread-compatible.
#ifndef DPNAV_CLIENT_LOADTEST_REPLAY_H_
#define DPNAV_CLIENT_LOADTEST_REPLAY_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "dpnav/v1/dpnav.pb.h"
#include "dpnav/v1/record.pb.h"

namespace dpnav::loadtest {

// A record larger than this is refused (a map header can be large, a
// request never is).
inline constexpr size_t kMaxRecordBytes = size_t{512} << 20;
inline constexpr size_t kMaxRecords = size_t{50} << 20;

struct ReplayRequest {
  int64_t arrival_unix_nanos = 0;
  // Index into Replay::maps of the header whose map an empty map_id means,
  // or -1 (the request names its map).
  int map_index = -1;
  // Exactly one is set.
  std::shared_ptr<v1::PlanPathRequest> plan_path;
  std::shared_ptr<v1::PlanPathsRequest> plan_paths;
};

struct Replay {
  std::vector<v1::RegisterMapRequest> maps;
  std::vector<ReplayRequest> requests;
  // The file ended inside its last record (a recording cut short by a
  // crash); the records before it were read.
  bool torn_tail = false;
};

// Reads a replay or a server recording. A torn last record ends the file
// (torn_tail); INVALID_ARGUMENT for a malformed record (with its index),
// NOT_FOUND for a missing file.
// Records with neither a request nor a map are skipped.
absl::StatusOr<Replay> ReadReplay(const std::string& path);

// Writes records (header records and requests) to `path`, replacing it.
absl::Status WriteReplay(const std::string& path, const std::vector<v1::RecordedRequest>& records);

// Sets the map id of every request that refers to header map `map_index`.
void BindMapId(Replay* replay, int map_index, const std::string& map_id);

}  // namespace dpnav::loadtest

#endif  // DPNAV_CLIENT_LOADTEST_REPLAY_H_
