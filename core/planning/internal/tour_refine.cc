// The continuous refinement of a tour found through sampled candidates: each
// pass-through point on a region's boundary slides along it (golden-section
// search of the two adjacent segments' length over the arc between the
// neighbouring samples), and vertices a free shortcut makes unneeded are
// dropped; every change keeps the segments free and the regions passed in
// order.
#include <cmath>
#include <numbers>

#include "core/planning/internal/tour_geometry.h"
#include "core/planning/internal/tour_search.h"

namespace dpnav::planning_internal {
namespace {

constexpr int kMaxSweeps = 30;
constexpr int kGoldenSteps = 60;

double LocalLength(const Polyline& path, size_t i, const Vec2& q) {
  double len = (q - path[i - 1]).norm();
  if (i + 1 < path.size()) len += (path[i + 1] - q).norm();
  return len;
}

bool KeepsTour(const CollisionChecker& checker, const std::vector<DeviationRegion>& regions,
               const Polyline& path, size_t i) {
  if (!checker.SegmentFree(path[i - 1], path[i])) return false;
  if (i + 1 < path.size() && !checker.SegmentFree(path[i], path[i + 1])) return false;
  return RegionsPassedInOrder(path, regions) == static_cast<int>(regions.size());
}

// Slides vertex i along its region's boundary; true when it moved.
bool SlideOnBoundary(const CollisionChecker& checker, const std::vector<DeviationRegion>& regions,
                     const DeviationRegion& region, size_t i, Polyline* path) {
  const Vec2 q0 = (*path)[i];
  const Vec2 rel = (q0 - region.centre).cwiseQuotient(Vec2(region.rx, region.ry));
  if (std::abs(rel.norm() - 1) > 1e-6) return false;  // Not on the boundary.
  const double theta0 = RegionAngle(region, q0);
  const double span = 2 * std::numbers::pi / kBoundarySamples;
  const double phi = (std::sqrt(5.0) - 1) / 2;
  double lo = theta0 - span, hi = theta0 + span;
  auto f = [&](double th) { return LocalLength(*path, i, RegionBoundaryPoint(region, th)); };
  double x1 = hi - phi * (hi - lo), x2 = lo + phi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int k = 0; k < kGoldenSteps; ++k) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - phi * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + phi * (hi - lo), f2 = f(x2);
    }
  }
  const double best = 0.5 * (lo + hi);
  const double old_len = LocalLength(*path, i, q0);
  for (double s = 1; s > 1e-3; s *= 0.5) {
    const Vec2 q = RegionBoundaryPoint(region, theta0 + s * (best - theta0));
    if (LocalLength(*path, i, q) >= old_len - 1e-12 * (1 + old_len)) continue;
    (*path)[i] = q;
    if (KeepsTour(checker, regions, *path, i)) return true;
    (*path)[i] = q0;
  }
  return false;
}

// Drops vertex i when the shortcut is free and keeps the tour.
bool DropVertex(const CollisionChecker& checker, const std::vector<DeviationRegion>& regions,
                size_t i, Polyline* path, std::vector<int>* tags) {
  const Polyline& p = *path;
  if (!checker.SegmentFree(p[i - 1], p[i + 1])) return false;
  Polyline shorter = p;
  shorter.erase(shorter.begin() + static_cast<long>(i));
  if (RegionsPassedInOrder(shorter, regions) != static_cast<int>(regions.size())) return false;
  *path = std::move(shorter);
  tags->erase(tags->begin() + static_cast<long>(i));
  return true;
}

}  // namespace

void RefineTour(const CollisionChecker& checker, const std::vector<DeviationRegion>& regions,
                std::vector<int>* region_of_vertex, Polyline* path) {
  std::vector<int>& tags = *region_of_vertex;
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool changed = false;
    for (size_t i = 1; i < path->size(); ++i) {
      const int k = tags[i];
      if (k < 0 || regions[k].IsPoint()) continue;
      changed = SlideOnBoundary(checker, regions, regions[k], i, path) || changed;
    }
    for (size_t i = 1; i + 1 < path->size();) {
      if (DropVertex(checker, regions, i, path, &tags)) {
        changed = true;
      } else {
        ++i;
      }
    }
    if (!changed) break;
  }
}

}  // namespace dpnav::planning_internal
