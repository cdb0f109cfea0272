// dp_plus's corner search: the shortest path from s to g whose bends are
// given obstacle corners (those inside the length ellipse, or near the
// current path), by A* over that visibility graph with its edges tested
// lazily (only when popped), only taut turns expanded, and obstacles that
// blocked a node's edges remembered to reject its later edges cheaply. It
// finds the better side of an obstacle, or a gap narrower than the
// skeleton's raster, that the initial path missed.
//
// Pure function over its inputs; per-call scratch only: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_DP_CORRIDOR_H_
#define DPNAV_CORE_PLANNING_INTERNAL_DP_CORRIDOR_H_

#include <cstdint>
#include <vector>

#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/internal/dp_taut.h"
#include "core/planning/stop_condition.h"

namespace dpnav::planning_internal {

struct CorridorStats {
  uint64_t collision_checks = 0;
  uint64_t expansions = 0;
  uint64_t relaxations = 0;
  uint64_t pushes = 0;
  uint64_t failed = 0;
  uint64_t quick_rejects = 0;
  StopReason stopped = StopReason::kNone;  // Set when `stop` ended the search.
};

// True when a free path from s to g through `corners` shorter than `bound`
// exists and was found within `max_checks` segment tests; it is written to
// *out (s and g included). Each segment of it was tested by `checker`.
// `view`, when given, rejects some blocked segments before the checker is
// asked (ObstacleView::SurelyBlocked). `weight` >= 1 orders the queue by
// g + weight * h: 1 is A* (the shortest path over the corners); larger
// weights expand far fewer nodes and return a path at most `weight` times
// longer than that shortest one.
// The search gives up (false) after `max_checks` segment tests or
// `max_relaxations` edge relaxations. Edges longer than `max_edge` are not
// considered (except into g); infinity for the exact search. `stop` is
// polled every few hundred queue pops (CorridorStats::stopped says why it
// ended early).
bool CorridorSearch(const std::vector<Corner>& corners, const CollisionChecker& checker,
                    const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                    uint64_t max_checks, uint64_t max_relaxations, double weight, double max_edge,
                    const StopCondition& stop, Polyline* out, CorridorStats* stats);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_DP_CORRIDOR_H_
