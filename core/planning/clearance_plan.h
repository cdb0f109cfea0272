// Planning with a wanted clearance c: a path that keeps at least c off the
// blocked set (the map's obstacles and its border) wherever the free space
// allows it, and through each passage narrower than that follows the
// skeleton (the medial axis: the most clearance that passage has), each such
// fallback passage reported with the clearance it gets.
//
// How: plan on the map grown by c (obstacles by InflateMap, the border by c
// strips). When that fails, the skeleton path on the map itself is sampled;
// runs of samples free in the grown map are joined by paths planned in it,
// the rest keeps the skeleton's course and is reported.
//
// Pure functions of their arguments: thread-safe.
#ifndef DPNAV_CORE_PLANNING_CLEARANCE_PLAN_H_
#define DPNAV_CORE_PLANNING_CLEARANCE_PLAN_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

// A stretch of the path (vertices first_vertex .. last_vertex) that keeps
// less than the wanted clearance: `clearance` is its own least clearance.
struct ClearancePassage {
  int first_vertex = 0;
  int last_vertex = 0;
  Vec2 from{0, 0}, to{0, 0};
  double clearance = 0;
};

struct ClearancePlanResult {
  PlanResult result;  // The path; on failure the map's own outcome.
  std::vector<ClearancePassage> fallbacks;
};

// The map a clearance c > 0 plans on: `map` grown by c, with c-wide strips
// along its border.
absl::StatusOr<Map> ClearanceMap(const Map& map, double clearance);

// `grown` must be PreparedMap::Create(ClearanceMap(base.map(), c)).
// INVALID_ARGUMENT unless c is finite and > 0.
absl::StatusOr<ClearancePlanResult> PlanWithClearance(const PreparedMap& base,
                                                      const PreparedMap& grown,
                                                      const PlanRequest& request, double clearance,
                                                      const StopCondition& stop = {});

// The second half of PlanWithClearance alone: the skeleton path on `base`,
// its runs free in `grown` re-planned there, the rest kept and reported. The
// route is the skeleton's even where the grown map has another way.
absl::StatusOr<ClearancePlanResult> PlanAlongSkeleton(const PreparedMap& base,
                                                      const PreparedMap& grown,
                                                      const PlanRequest& request, double clearance,
                                                      const StopCondition& stop = {});

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_CLEARANCE_PLAN_H_
