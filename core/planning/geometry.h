// Plane geometry shared by every part of dpnav: points, boxes, segments.
// All functions are pure and thread-safe.
#ifndef DPNAV_CORE_PLANNING_GEOMETRY_H_
#define DPNAV_CORE_PLANNING_GEOMETRY_H_

#include <algorithm>
#include <cmath>
#include <vector>

#include "Eigen/Core"

namespace dpnav {

using Vec2 = Eigen::Vector2d;
using Polyline = std::vector<Vec2>;

// A closed axis-aligned box [min.x, max.x] x [min.y, max.y].
struct Box {
  Vec2 min{0, 0};
  Vec2 max{0, 0};

  double Width() const { return max.x() - min.x(); }
  double Height() const { return max.y() - min.y(); }
  bool ContainsClosed(const Vec2& p) const {
    return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
  }
  bool ContainsOpen(const Vec2& p) const {
    return p.x() > min.x() && p.x() < max.x() && p.y() > min.y() && p.y() < max.y();
  }
  // True when the open interiors of the two boxes meet.
  bool InteriorsOverlap(const Box& o) const {
    return min.x() < o.max.x() && o.min.x() < max.x() && min.y() < o.max.y() && o.min.y() < max.y();
  }
  Box Grown(double r) const { return Box{min - Vec2(r, r), max + Vec2(r, r)}; }
};

inline bool IsFinite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

inline double PathLength(const Polyline& path) {
  double len = 0;
  for (size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

// Twice the signed area of triangle (a, b, c): > 0 when c is left of a->b.
inline double Cross(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// True when the segment a-b passes through the open interior of `box`
// (touching its boundary, or running along an edge, does not count).
// Exact for finite doubles: the Liang-Barsky clip is done with strict
// inequalities on the open box.
inline bool SegmentEntersOpenBox(const Vec2& a, const Vec2& b, const Box& box) {
  double t0 = 0.0, t1 = 1.0;
  const double d[2] = {b.x() - a.x(), b.y() - a.y()};
  const double p0[2] = {a.x(), a.y()};
  const double lo[2] = {box.min.x(), box.min.y()};
  const double hi[2] = {box.max.x(), box.max.y()};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0) {
      if (p0[k] <= lo[k] || p0[k] >= hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - p0[k]) / d[k];
    double tb = (hi[k] - p0[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return false;
  }
  // The open intersection interval (t0, t1) is non-empty; its midpoint must be
  // strictly inside (guards against rounding at corners).
  const Vec2 m = a + (b - a) * (0.5 * (t0 + t1));
  return box.ContainsOpen(m);
}

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_GEOMETRY_H_
