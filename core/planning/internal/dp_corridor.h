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

// What bounds one corner search.
struct CorridorLimits {
  double bound = 0;              // Only paths strictly shorter than this.
  uint64_t max_checks = 0;       // Segment tests before giving up.
  uint64_t max_relaxations = 0;  // Edge relaxations before giving up.
  // >= 1: the queue is ordered by g + weight * h. 1 is A* (the shortest path
  // over the corners); larger weights expand far fewer nodes and return a
  // path at most `weight` times longer than that shortest one.
  double weight = 1;
  // Edges longer than this are not considered (except into g); infinity
  // for the exact search.
  double max_edge = 0;
};

// True when a free path from s to g through `corners` shorter than
// `limits.bound` exists and was found within the limits; it is written to
// *out (s and g included). Each segment of it was tested by `checker`.
// `view`, when given, rejects some blocked segments before the checker is
// asked (ObstacleView::SurelyBlocked). The search gives up (false) at
// `limits.max_checks` segment tests or `limits.max_relaxations` edge
// relaxations. `stop` is polled every few hundred queue pops
// (CorridorStats::stopped says why it ended early).
bool CorridorSearch(const std::vector<Corner>& corners, const CollisionChecker& checker,
                    const ObstacleView* view, const Vec2& s, const Vec2& g,
                    const CorridorLimits& limits, const StopCondition& stop, Polyline* out,
                    CorridorStats* stats);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_DP_CORRIDOR_H_
