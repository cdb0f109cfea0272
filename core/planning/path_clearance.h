// A path's clearance: the least distance from any of its points to the
// blocked set (the obstacles of the map as given, i.e. already grown by the
// robot radius when the map is a PreparedMap's, and the outside of the map's
// bounds), and where on the path it occurs. Exact: segment-to-box distances
// in closed form. Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_PATH_CLEARANCE_H_
#define DPNAV_CORE_PLANNING_PATH_CLEARANCE_H_

#include <cstddef>

#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav {

struct PathClearance {
  double clearance = 0;  // 0 where the path touches an obstacle or the border.
  Vec2 where{0, 0};      // The point of the path where it occurs (first found).
  size_t segment = 0;    // Index of the segment holding `where`.
};

// The distance between segment a-b and the closed box (0 when they meet),
// and the point of the segment nearest the box.
double SegmentBoxDistance(const Vec2& a, const Vec2& b, const Box& box, Vec2* nearest = nullptr);

// An empty path has clearance 0 at the origin.
PathClearance MinClearance(const Map& map, const Polyline& path);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PATH_CLEARANCE_H_
