// dp_plus's corner search over the map's prepared visibility graph: the
// shortest path from s to g that is shorter than a known bound (the taut
// skeleton path's length), by A* over the graph's corner edges (tested once,
// when the graph was built) plus the start's and goal's edges (tested lazily,
// only when popped). The bound prunes every corner outside the ellipse
// |s - q| + |q - g| < bound, and obstacles that blocked an edge of s or g are
// remembered to reject their later edges without a full test.
//
// Pure function over its inputs; per-thread scratch: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_DP_VIS_H_
#define DPNAV_CORE_PLANNING_INTERNAL_DP_VIS_H_

#include <cstdint>

#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/internal/dp_taut.h"
#include "core/planning/stop_condition.h"
#include "core/planning/visibility_graph.h"

namespace dpnav::planning_internal {

struct VisSearchStats {
  uint64_t collision_checks = 0;  // Full segment tests.
  uint64_t quick_rejects = 0;     // Edges rejected by a remembered obstacle.
  uint64_t expansions = 0;
  StopReason stopped = StopReason::kNone;  // Set when `stop` ended the search.
};

// True when a free path from s to g shorter than `bound` exists; the
// shortest one is written to *out (s, corners, g; no repeated points). False
// when there is none (then the path of length `bound` is the shortest) or
// `stop` fired (stats->stopped). Exact: the same optimum as
// VisibilityGraph::ShortestPath whenever that is shorter than `bound`.
// `view` (optional, built from `checker`) supplies the obstacle that blocked
// an edge.
bool BoundedVisibilitySearch(const VisibilityGraph& graph, const CollisionChecker& checker,
                             const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                             const StopCondition& stop, Polyline* out, VisSearchStats* stats);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_DP_VIS_H_
