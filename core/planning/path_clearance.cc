#include "core/planning/path_clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace dpnav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2 NearestOnSegment(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0) return a;
  return a + std::clamp((p - a).dot(d) / len2, 0.0, 1.0) * d;
}

// The first point of a-b in the closed box, when they meet (Liang-Barsky
// with closed bounds).
bool SegmentMeetsClosedBox(const Vec2& a, const Vec2& b, const Box& box, Vec2* at) {
  double t0 = 0, t1 = 1;
  const Vec2 d = b - a;
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (a[k] < box.min[k] || a[k] > box.max[k]) return false;
      continue;
    }
    double ta = (box.min[k] - a[k]) / d[k], tb = (box.max[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  *at = a + t0 * d;
  return true;
}

struct Best {
  PathClearance c{kInf, Vec2(0, 0), 0};
  void Offer(double d, const Vec2& where, size_t segment) {
    if (d < c.clearance) c = {d, where, segment};
  }
};

// Distance to the outside of the bounds: linear along a segment, so least at
// an end.
void OfferBorder(const Box& bounds, const Polyline& path, Best* best) {
  for (size_t i = 0; i < path.size(); ++i) {
    const Vec2& p = path[i];
    const double d = std::max(0.0, std::min({p.x() - bounds.min.x(), bounds.max.x() - p.x(),
                                             p.y() - bounds.min.y(), bounds.max.y() - p.y()}));
    best->Offer(d, p, i == 0 ? 0 : i - 1);
  }
}

void OfferBoxes(const std::vector<Box>& boxes, const Polyline& path, Best* best) {
  for (size_t i = 0; i + 1 < path.size() || (i == 0 && path.size() == 1); ++i) {
    const Vec2& a = path[i];
    const Vec2& b = path.size() == 1 ? path[0] : path[i + 1];
    for (const Box& box : boxes) {
      Vec2 at;
      const double d = SegmentBoxDistance(a, b, box, &at);
      best->Offer(d, at, i);
    }
  }
}

// Grids: the blocked cells within `reach` of each segment; exact once the
// best found is below `reach` (no farther cell can be nearer).
void OfferCells(const OccupancyGrid& g, const Polyline& path, double reach, Best* best) {
  const double r = g.resolution;
  auto cell = [&](double v, double o, int n) {
    return static_cast<int>(std::clamp(std::floor((v - o) / r), 0.0, static_cast<double>(n - 1)));
  };
  for (size_t i = 0; i + 1 < path.size() || (i == 0 && path.size() == 1); ++i) {
    const Vec2& a = path[i];
    const Vec2& b = path.size() == 1 ? path[0] : path[i + 1];
    const double grow = std::min(reach, best->c.clearance);
    const Vec2 lo = a.cwiseMin(b) - Vec2(grow, grow), hi = a.cwiseMax(b) + Vec2(grow, grow);
    for (int j = cell(lo.y(), g.origin.y(), g.height); j <= cell(hi.y(), g.origin.y(), g.height);
         ++j) {
      for (int k = cell(lo.x(), g.origin.x(), g.width); k <= cell(hi.x(), g.origin.x(), g.width);
           ++k) {
        if (!g.Blocked(k, j)) continue;
        const Box box{g.origin + Vec2(k * r, j * r), g.origin + Vec2((k + 1) * r, (j + 1) * r)};
        Vec2 at;
        const double d = SegmentBoxDistance(a, b, box, &at);
        best->Offer(d, at, i);
      }
    }
  }
}

}  // namespace

double SegmentBoxDistance(const Vec2& a, const Vec2& b, const Box& box, Vec2* nearest) {
  Vec2 at;
  if (SegmentMeetsClosedBox(a, b, box, &at)) {
    if (nearest != nullptr) *nearest = at;
    return 0;
  }
  // Disjoint convex sets: the least distance is from an end of the segment
  // to the box, or from a corner of the box to the segment.
  double best = kInf;
  Vec2 where = a;
  for (const Vec2& p : {a, b}) {
    const double d = (p - p.cwiseMax(box.min).cwiseMin(box.max)).norm();
    if (d < best) best = d, where = p;
  }
  for (const Vec2& c :
       {box.min, box.max, Vec2(box.min.x(), box.max.y()), Vec2(box.max.x(), box.min.y())}) {
    const Vec2 q = NearestOnSegment(a, b, c);
    const double d = (q - c).norm();
    if (d < best) best = d, where = q;
  }
  if (nearest != nullptr) *nearest = where;
  return best;
}

PathClearance MinClearance(const Map& map, const Polyline& path) {
  if (path.empty()) return {};
  Best best;
  OfferBorder(MapBounds(map), path, &best);
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    OfferBoxes(w->obstacles, path, &best);
    return best.c;
  }
  const OccupancyGrid& g = std::get<OccupancyGrid>(map);
  for (double reach = 4 * g.resolution;; reach *= 4) {
    OfferCells(g, path, reach, &best);
    if (best.c.clearance <= reach) break;
  }
  return best.c;
}

}  // namespace dpnav
