// Closed-form geometry of deviation regions for tours: where a segment meets
// an ellipse, points on its boundary, distance bounds between regions.
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_TOUR_GEOMETRY_H_
#define DPNAV_CORE_PLANNING_INTERNAL_TOUR_GEOMETRY_H_

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "core/planning/geometry.h"
#include "core/planning/tour.h"

namespace dpnav::planning_internal {

// Relative slack of every region test: points computed on the boundary (by
// cos/sin) must count as inside.
inline constexpr double kRegionSlack = 1e-9;

// The parameters [t0, t1] within [0, 1] of the points of segment a-b inside
// `region`, or nullopt.
inline std::optional<std::pair<double, double>> SegmentInRegion(const Vec2& a, const Vec2& b,
                                                                const DeviationRegion& region) {
  if (region.IsPoint()) {
    const Vec2 d = b - a;
    const double len2 = d.squaredNorm();
    const double t = len2 == 0 ? 0.0 : std::clamp((region.centre - a).dot(d) / len2, 0.0, 1.0);
    const double scale = std::max({1.0, d.norm(), region.centre.norm()});
    if ((a + t * d - region.centre).norm() > kRegionSlack * scale) return std::nullopt;
    return std::make_pair(t, t);
  }
  const Vec2 r(region.rx, region.ry);
  const Vec2 u = (a - region.centre).cwiseQuotient(r);
  const Vec2 w = (b - a).cwiseQuotient(r);
  const double qa = w.squaredNorm(), qb = 2 * u.dot(w), qc = u.squaredNorm() - (1 + kRegionSlack);
  if (qa == 0) {
    if (qc > 0) return std::nullopt;
    return std::make_pair(0.0, 1.0);
  }
  const double disc = qb * qb - 4 * qa * qc;
  if (disc < 0) return std::nullopt;
  const double s = std::sqrt(disc);
  const double t0 = std::max(0.0, (-qb - s) / (2 * qa));
  const double t1 = std::min(1.0, (-qb + s) / (2 * qa));
  if (t0 > t1) return std::nullopt;
  return std::make_pair(t0, t1);
}

inline Vec2 RegionBoundaryPoint(const DeviationRegion& region, double angle) {
  return region.centre + Vec2(region.rx * std::cos(angle), region.ry * std::sin(angle));
}

// The boundary angle of a point (the inverse of RegionBoundaryPoint on it).
inline double RegionAngle(const DeviationRegion& region, const Vec2& p) {
  return std::atan2((p.y() - region.centre.y()) / region.ry,
                    (p.x() - region.centre.x()) / region.rx);
}

// A lower bound of the distance from p to the region (its bounding disc).
inline double DistanceBound(const Vec2& p, const DeviationRegion& region) {
  return std::max(0.0, (p - region.centre).norm() - std::max(region.rx, region.ry));
}

// A lower bound of the distance between two regions' points.
inline double DistanceBound(const DeviationRegion& a, const DeviationRegion& b) {
  return std::max(0.0, (a.centre - b.centre).norm() - std::max(a.rx, a.ry) - std::max(b.rx, b.ry));
}

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_TOUR_GEOMETRY_H_
