// `dpnav-loadtest synth`: a replay of random start/goal pairs on one map.
// Pure function of its options (the same seed gives the same file);
// thread-compatible.
#ifndef DPNAV_CLIENT_LOADTEST_SYNTH_H_
#define DPNAV_CLIENT_LOADTEST_SYNTH_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "dpnav/v1/record.pb.h"

namespace dpnav::loadtest {

struct SynthOptions {
  std::string map_path;
  int64_t requests = 1000;
  uint64_t seed = 1;
  // Arrival times: `rate` requests per second, Poisson (exponential gaps)
  // or evenly spaced.
  double rate = 100;
  bool poisson = true;
  std::string planner;  // Empty: the server's default (dp_plus).
  double robot_radius = 0;
};

// Record 0 is the header: the map file as an EncodedMap (the server decodes
// it), with the preparation options. Then one PlanPath request per query,
// map_id empty (bound to the header's map when replayed), start and goal
// drawn uniformly from the map's bounds until both are free points of the
// map grown by robot_radius (core/collision.h decides).
absl::StatusOr<std::vector<v1::RecordedRequest>> Synthesize(const SynthOptions& options);

}  // namespace dpnav::loadtest

#endif  // DPNAV_CLIENT_LOADTEST_SYNTH_H_
