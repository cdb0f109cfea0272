// Path improvement by dynamic programming (paper III.2, eq. 5) and dpnav's
// improved variant. Pure functions over an immutable checker: thread-safe.
#ifndef DPNAV_CORE_PLANNING_DP_REFINER_H_
#define DPNAV_CORE_PLANNING_DP_REFINER_H_

#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/plan_types.h"
#include "core/planning/stop_condition.h"
#include "core/planning/visibility_graph.h"

namespace dpnav {

// The paper's method: a W x W grid of cells of size c centred on every inner
// via point; eq. (5) picks the best combination, with the exact collision test
// on every transition; repeated around the new via points until an iteration
// gains less than `options.tolerance` or `max_iterations` is reached.
// `options` must be resolved (no zeros). The result is never longer than
// `initial` and always free when `initial` is. Returns kOk, or the stop
// reason (the best path so far is still written to *out).
PlanOutcome RefineDp(const Polyline& initial, const CollisionChecker& checker,
                     const DpOptions& options, const StopCondition& stop, Polyline* out,
                     PlanCounters* counters);

// dpnav's default refinement (core/internal/dp_plus.cc): the initial path
// pulled taut in its homotopy class (exact there), then a search over the
// obstacle corners that can bend a shorter path (those inside the ellipse of
// the current length; within work budgets) to move it to a better class, the
// result pulled taut again. Same contract as RefineDp; deterministic.
// With `visibility` (the map's prepared visibility graph, see
// PreparedMap::refinement_visibility) the corner search is the exact search
// over that graph, bounded by the taut length: the result is then the exact
// shortest path. *exact (when given) says whether the result was proven the
// exact shortest path (the graph's search settled it, or it is straight).
PlanOutcome RefineDpPlus(const Polyline& initial, const CollisionChecker& checker,
                         const DpOptions& options, const StopCondition& stop, Polyline* out,
                         PlanCounters* counters, const VisibilityGraph* visibility = nullptr,
                         bool* exact = nullptr);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_DP_REFINER_H_
