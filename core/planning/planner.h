// Plan(): the one entry point for planning a path on a prepared map, with
// every planner behind it (skeleton, dp, dp_plus, visibility).
// Thread-safe: many threads may plan on one PreparedMap at once.
#ifndef DPNAV_CORE_PLANNING_PLANNER_H_
#define DPNAV_CORE_PLANNING_PLANNER_H_

#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

// Validates the request (INVALID_ARGUMENT, START_/GOAL_OUTSIDE_MAP,
// START_/GOAL_OCCUPIED), applies the goal tolerance, runs the planner and
// fills timings and counters. Never throws; a failure is a typed outcome.
PlanResult Plan(const PreparedMap& map, const PlanRequest& request, const StopCondition& stop = {});

// DpOptions with defaults filled in for `map` (paper: W = 3, c = 100 mm on a
// 13 m plane, i.e. c = 1/130 of the map's longer side unless given).
absl::StatusOr<DpOptions> ResolveDpOptions(const PreparedMap& map, PlannerKind planner,
                                           const DpOptions& given);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PLANNER_H_
