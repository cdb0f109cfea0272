// The one table of dpnav's planners: per PlannerKind its name, whether it
// takes DpOptions and their defaults, and the functions that run it (the
// graph search that gives the initial path, then the refinement). Plan(),
// PlannerKindName/ParsePlannerKind and every other layer's table (the
// server's proto enum rows in server/status_mapping.cc, the client's names)
// read it, so a planner is added here and in those rows only.
//
// A constant table of pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_PLANNER_REGISTRY_H_
#define DPNAV_CORE_PLANNING_PLANNER_REGISTRY_H_

#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/planning/geometry.h"
#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

// Finds the initial path between two free points, filling *initial and the
// graph's counters in *result (and its message when the outcome is not kOk).
using PlannerSearchFn = PlanOutcome (*)(const PreparedMap& map, const Vec2& start, const Vec2& goal,
                                        const StopCondition& stop, Polyline* initial,
                                        PlanResult* result);
// Turns the initial path into result->path (DpOptions already resolved).
using PlannerRefineFn = PlanOutcome (*)(const PreparedMap& map, const Polyline& initial,
                                        const DpOptions& dp, const StopCondition& stop,
                                        PlanResult* result);

struct PlannerInfo {
  PlannerKind kind;
  absl::string_view name;  // "dp_plus": CLI flags, metrics labels, JSON.
  bool uses_dp_options;    // Takes W, c, iterations and tolerance.
  // DpOptions defaults (when uses_dp_options); the cell size and tolerance
  // scale with the map (ResolveDpOptions).
  int default_window;
  int default_max_iterations;
  PlannerSearchFn search;
  PlannerRefineFn refine;  // nullptr: the search's path is the answer.
};

// Every planner, in PlannerKind order.
absl::Span<const PlannerInfo> AllPlanners();
const PlannerInfo& GetPlannerInfo(PlannerKind kind);
// nullptr for a name no planner has.
const PlannerInfo* FindPlannerByName(absl::string_view name);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PLANNER_REGISTRY_H_
