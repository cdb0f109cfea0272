// The clearance/length dial: one weight w in [0, 1] between the shortest
// path and the widest one. w = 0 is the request's own planner (dp_plus: the
// shortest); w = 1 is the skeleton path (the medial axis: the most clearance
// its route has). In between, the path keeps c = w * C off the blocked set
// where the map allows it, C being the greatest clearance along the skeleton
// path between start and goal, and follows the skeleton through passages
// narrower than that, each reported (PlanAlongSkeleton). The route is the
// skeleton path's throughout (unlike min_clearance, which takes a detour
// that keeps c everywhere when there is one), so the dial trades length for
// clearance on one route: at w = 0.5 the robot keeps half the clearance of
// the widest place it passes, wherever that much fits.
//
// Pure functions of their arguments: thread-safe.
#ifndef DPNAV_CORE_PLANNING_CLEARANCE_DIAL_H_
#define DPNAV_CORE_PLANNING_CLEARANCE_DIAL_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"
#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

// INVALID_ARGUMENT unless w is finite and in [0, 1].
absl::Status CheckClearanceWeight(double w);

// The greatest clearance of `path` (distance to the blocked set of `map`)
// over its vertices and points at most PathLength / kRouteClearanceSamples
// apart along it: within half that spacing of the true greatest (clearance
// is 1-Lipschitz). 0 for an empty path.
inline constexpr int kRouteClearanceSamples = 512;
double RouteClearance(const Map& map, const Polyline& path);

struct ClearanceWeightResult {
  ClearancePlanResult plan;     // Path, outcome and fallback passages.
  double clearance_target = 0;  // c = w * C (0 for w = 0).
};

// Plans `request` with the dial at `weight` on `base` (its map is already
// grown by the robot radius). The map grown by c is prepared here, per call.
// w = 1: the skeleton path, as one fallback passage (it keeps less than C
// everywhere but at its widest point). INVALID_ARGUMENT for a bad weight;
// planning failures are the result's outcome.
absl::StatusOr<ClearanceWeightResult> PlanWithClearanceWeight(const PreparedMap& base,
                                                              const PlanRequest& request,
                                                              double weight,
                                                              const StopCondition& stop = {});

// The skeleton path `path` on `map` as the w = 1 answer: one passage, the
// whole path, with its least clearance.
ClearancePassage WholePathPassage(const Map& map, const Polyline& path);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_CLEARANCE_DIAL_H_
