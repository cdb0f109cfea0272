// The taut pull ("rubber band") behind dp_plus: a free polyline pulled tight
// without changing which side of each obstacle it passes, by replacing each
// via point with the convex-hull chain of the obstacle corners inside the
// triangle it forms with its neighbours (the corners come from an
// ObstacleView, obstacle_view.h).
//
// The free functions are pure; PullTaut reads the view and the checker only.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_DP_TAUT_H_
#define DPNAV_CORE_PLANNING_INTERNAL_DP_TAUT_H_

#include <cstdint>
#include <vector>

#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/internal/obstacle_view.h"

namespace dpnav::planning_internal {

// The vertices strictly between a and c of the chain from a to c along the
// convex hull of `points` plus a and c, on the side of the line a-c where
// `side` > 0 means left of a->c. Every point must lie on that side (or on the
// line). Collinear vertices are dropped. `points` is reordered. Returns false
// when a or c is not a hull vertex (degenerate input).
bool HullChain(const Vec2& a, const Vec2& c, double side, std::vector<Vec2>* points,
               std::vector<Vec2>* chain);

// Consecutive duplicate points removed.
Polyline Dedup(const Polyline& path);

struct TautStats {
  int passes = 0;
  uint64_t collision_checks = 0;
};

// Pulls `path` (free, endpoints fixed) tight in its homotopy class: every
// inner via point is replaced by the hull chain of the obstacles inside the
// triangle it forms with its neighbours (dropped when that triangle is free),
// pass after pass until nothing changes or `max_passes`. The result bends
// only at obstacle corners, and at a fixed point it is the shortest path of
// that class. With `checked`, every replacement is confirmed by the checker
// first (slower; for the rare numerically degenerate case). Returns false
// when a pass limit was hit before convergence.
bool PullTaut(const ObstacleView& view, const CollisionChecker& checker, bool checked,
              int max_passes, Polyline* path, TautStats* stats);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_DP_TAUT_H_
