// Oracles for orders, computed from first principles for tests: whether a
// polyline visits waypoint regions (points, discs, axis-aligned ellipses) in
// order, and the exact clearance of a point or of a free polyline from a
// rectangle world's boxes and border. Header-only. Pure: thread-safe.
#ifndef DPNAV_TESTS_TESTING_ORDER_CHECK_H_
#define DPNAV_TESTS_TESTING_ORDER_CHECK_H_

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav::testing {

// A waypoint's region: the ellipse of semi-axes rx, ry around (x, y);
// rx = ry = 0 is the point itself.
struct OrderRegion {
  double x = 0, y = 0, rx = 0, ry = 0;
};

// The distance from p to segment a-b after dividing x by sx and y by sy
// (an axis-aligned ellipse of semi-axes sx, sy becomes the unit disc).
inline double ScaledSegmentDistance(Vec2 p, Vec2 a, Vec2 b, double sx = 1, double sy = 1) {
  const Vec2 s(1 / sx, 1 / sy);
  p = p.cwiseProduct(s), a = a.cwiseProduct(s), b = b.cwiseProduct(s);
  const Vec2 d = b - a;
  const double t =
      d.squaredNorm() == 0 ? 0 : std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

// The first segment index >= `from` of `path` that meets the region (within
// `tol` world units), or -1.
inline int FirstVisit(const std::vector<Vec2>& path, const OrderRegion& w, int from, double tol) {
  const Vec2 p(w.x, w.y);
  for (int k = std::max(from, 0); k + 1 < static_cast<int>(path.size()); ++k) {
    const bool in = w.rx == 0 ? ScaledSegmentDistance(p, path[k], path[k + 1]) <= tol
                              : ScaledSegmentDistance(p, path[k], path[k + 1], w.rx, w.ry) <=
                                    1 + tol / std::min(w.rx, w.ry);
    if (in) return k;
  }
  return -1;
}

// True when `path` visits every region, each at or after the segment where
// it visited the one before.
inline bool VisitsInOrder(const std::vector<Vec2>& path, const std::vector<OrderRegion>& regions,
                          double tol) {
  int at = 0;
  for (const OrderRegion& w : regions) {
    at = FirstVisit(path, w, at, tol);
    if (at < 0) return false;
  }
  return true;
}

// The distance from p to the nearest box or to the map's border (0 inside).
inline double PointClearance(const RectWorld& world, const Vec2& p) {
  double best = std::min({p.x() - world.origin.x(), world.origin.x() + world.width - p.x(),
                          p.y() - world.origin.y(), world.origin.y() + world.height - p.y()});
  for (const Box& b : world.obstacles) {
    const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
    const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
    best = std::min(best, std::hypot(dx, dy));
  }
  return std::max(best, 0.0);
}

// The least clearance of a polyline that enters no box's interior: between
// a segment and a disjoint box (or the border's lines) the least distance is
// at an end of the segment or at a corner of the box.
inline double FreePathClearance(const RectWorld& world, const std::vector<Vec2>& path) {
  double best = 1e300;
  for (const Vec2& p : path) best = std::min(best, PointClearance(world, p));
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    for (const Box& b : world.obstacles) {
      for (const Vec2& c : {b.min, b.max, Vec2(b.min.x(), b.max.y()), Vec2(b.max.x(), b.min.y())}) {
        best = std::min(best, ScaledSegmentDistance(c, path[k], path[k + 1]));
      }
    }
  }
  return best;
}

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_ORDER_CHECK_H_
