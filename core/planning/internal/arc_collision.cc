#include "core/planning/internal/arc_collision.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <variant>

namespace dpnav::planning_internal {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// The arc counter-clockwise: its first angle and its (non-negative) sweep.
void Ccw(const PathArc& arc, double* from, double* sweep) {
  *from = arc.sweep >= 0 ? arc.start_angle : arc.start_angle + arc.sweep;
  *sweep = std::abs(arc.sweep);
}

bool AngleOnArc(double angle, double from, double sweep) {
  double d = std::fmod(angle - from, kTwoPi);
  if (d < 0) d += kTwoPi;
  constexpr double kSlack = 1e-12;
  return d <= sweep + kSlack || d >= kTwoPi - kSlack;
}

// The circle meets the line coordinate[axis] = value at angles whose other
// coordinate lies in [lo, hi]: true when one of them is on the arc.
bool MeetsEdge(const PathArc& arc, int axis, double value, double lo, double hi, double from,
               double sweep) {
  const int other = 1 - axis;
  const double d = value - arc.centre[axis];
  if (std::abs(d) > arc.radius) return false;
  const double h = std::sqrt(std::max(0.0, arc.radius * arc.radius - d * d));
  for (double sign : {-1.0, 1.0}) {
    const double o = arc.centre[other] + sign * h;
    if (o < lo || o > hi) continue;
    Vec2 rel;
    rel[axis] = d;
    rel[other] = sign * h;
    if (AngleOnArc(std::atan2(rel.y(), rel.x()), from, sweep)) return true;
  }
  return false;
}

}  // namespace

Box ArcBounds(const PathArc& arc) {
  const Vec2 a = arc.StartPoint(), b = arc.EndPoint();
  Box box{a.cwiseMin(b), a.cwiseMax(b)};
  double from, sweep;
  Ccw(arc, &from, &sweep);
  for (int k = 0; k < 4; ++k) {
    const double angle = k * std::numbers::pi / 2;
    if (!AngleOnArc(angle, from, sweep)) continue;
    const Vec2 p = arc.PointAt(angle);
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
  }
  return box;
}

bool ArcMeetsClosedBox(const PathArc& arc, const Box& box) {
  if (box.ContainsClosed(arc.StartPoint()) || box.ContainsClosed(arc.EndPoint())) return true;
  if (arc.radius == 0) return false;
  double from, sweep;
  Ccw(arc, &from, &sweep);
  for (int axis = 0; axis < 2; ++axis) {
    const int other = 1 - axis;
    for (double value : {box.min[axis], box.max[axis]}) {
      if (MeetsEdge(arc, axis, value, box.min[other], box.max[other], from, sweep)) return true;
    }
  }
  return false;
}

ArcFreeTest::ArcFreeTest(const Map& map, double margin, int64_t max_cells_scanned)
    : map_(map), margin_(margin), cells_left_(max_cells_scanned) {}

absl::StatusOr<bool> ArcFreeTest::Free(const PathArc& arc) {
  const Box reach = ArcBounds(arc).Grown(margin_);
  const Box bounds = MapBounds(map_);
  if (!bounds.ContainsClosed(reach.min) || !bounds.ContainsClosed(reach.max)) return false;
  if (const auto* w = std::get_if<RectWorld>(&map_)) {
    for (const Box& b : w->obstacles) {
      const Box grown = b.Grown(margin_);
      if (grown.max.x() < reach.min.x() || grown.min.x() > reach.max.x() ||
          grown.max.y() < reach.min.y() || grown.min.y() > reach.max.y()) {
        continue;
      }
      if (ArcMeetsClosedBox(arc, grown)) return false;
    }
    return true;
  }
  const OccupancyGrid& g = std::get<OccupancyGrid>(map_);
  const double r = g.resolution;
  auto cell = [&](double v, double o, int n) {
    return static_cast<int>(std::clamp(std::floor((v - o) / r), 0.0, static_cast<double>(n - 1)));
  };
  const int i0 = cell(reach.min.x(), g.origin.x(), g.width);
  const int i1 = cell(reach.max.x(), g.origin.x(), g.width);
  const int j0 = cell(reach.min.y(), g.origin.y(), g.height);
  const int j1 = cell(reach.max.y(), g.origin.y(), g.height);
  cells_left_ -= static_cast<int64_t>(i1 - i0 + 1) * (j1 - j0 + 1);
  if (cells_left_ < 0) {
    return absl::ResourceExhaustedError("turning radius: too many grid cells to test the arcs");
  }
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      if (g.Blocked(i, j) && ArcMeetsClosedBox(arc, g.CellBox(i, j).Grown(margin_))) return false;
    }
  }
  return true;
}

}  // namespace dpnav::planning_internal
