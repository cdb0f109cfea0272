#include "core/internal/dp_taut.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace dpnav::internal {
namespace {

// A triangle with counter-clockwise vertices and its bounding box.
struct Tri {
  Vec2 p[3];
  double minx, maxx, miny, maxy;
};

// False when (a, b, c) has no area.
bool MakeTri(const Vec2& a, const Vec2& b, const Vec2& c, Tri* t) {
  const double area = Cross(a, b, c);
  if (area == 0) return false;
  t->p[0] = a;
  t->p[1] = area > 0 ? b : c;
  t->p[2] = area > 0 ? c : b;
  t->minx = std::min({a.x(), b.x(), c.x()});
  t->maxx = std::max({a.x(), b.x(), c.x()});
  t->miny = std::min({a.y(), b.y(), c.y()});
  t->maxy = std::max({a.y(), b.y(), c.y()});
  return true;
}

// True when the open box and the open triangle overlap (separating axes:
// the two box axes and the three edge normals).
bool BoxMeetsTri(double x0, double y0, double x1, double y1, const Tri& t) {
  if (t.maxx <= x0 || t.minx >= x1 || t.maxy <= y0 || t.miny >= y1) return false;
  for (int k = 0; k < 3; ++k) {
    const Vec2& p = t.p[k];
    const Vec2& q = t.p[(k + 1) % 3];
    const double ex = q.x() - p.x(), ey = q.y() - p.y();
    // The box corner farthest to the left of p->q (inside is left).
    const double cx = ey < 0 ? x1 : x0;
    const double cy = ex > 0 ? y1 : y0;
    if (ex * (cy - p.y()) - ey * (cx - p.x()) <= 0) return false;
  }
  return true;
}

bool InClosedTri(const Vec2& q, const Tri& t) {
  return Cross(t.p[0], t.p[1], q) >= 0 && Cross(t.p[1], t.p[2], q) >= 0 &&
         Cross(t.p[2], t.p[0], q) >= 0;
}

// Adds the corners of box [x0, x1] x [y0, y1] that lie in the closed
// triangle and strictly on the `side` of a->c.
void AddCorners(double x0, double y0, double x1, double y1, const Tri& t, const Vec2& a,
                const Vec2& c, double side, std::vector<Vec2>* out) {
  const Vec2 corners[4] = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x0, y1), Vec2(x1, y1)};
  for (const Vec2& q : corners) {
    if (side * Cross(a, c, q) > 0 && InClosedTri(q, t)) out->push_back(q);
  }
}

}  // namespace

ObstacleView::ObstacleView(const CollisionChecker& checker) {
  rect_ = dynamic_cast<const RectCollisionChecker*>(&checker);
  if (rect_ == nullptr) grid_ = dynamic_cast<const GridCollisionChecker*>(&checker);
  if (rect_ != nullptr) boxes_ = rect_->obstacles();
}

void ObstacleView::Focus(const Box& region) {
  if (rect_ == nullptr) return;
  boxes_.clear();
  for (const Box& b : rect_->obstacles()) {
    if (b.max.x() >= region.min.x() && b.min.x() <= region.max.x() && b.max.y() >= region.min.y() &&
        b.min.y() <= region.max.y()) {
      boxes_.push_back(b);
    }
  }
  work_ += rect_->obstacles().size();
}

int ObstacleView::TriangleCorners(const Vec2& a, const Vec2& b, const Vec2& c,
                                  std::vector<Vec2>* out) const {
  const double side = Cross(a, c, b) > 0 ? 1.0 : -1.0;
  if (rect_ != nullptr) {
    Tri t;
    if (!MakeTri(a, b, c, &t)) return 0;
    return RectCorners(t.p, a, c, side, out);
  }
  if (grid_ != nullptr) {
    const OccupancyGrid& g = grid_->grid();
    const double inv = 1.0 / g.resolution;
    const Vec2 tc[3] = {(a - g.origin) * inv, (b - g.origin) * inv, (c - g.origin) * inv};
    const size_t first = out->size();
    const int hits = GridCorners(tc, tc[0], tc[2], side, out);
    if (g.resolution != 1.0 || g.origin != Vec2(0, 0)) {
      for (size_t k = first; k < out->size(); ++k) {
        (*out)[k] = g.origin + (*out)[k] * g.resolution;
      }
    }
    return hits;
  }
  return 0;
}

int ObstacleView::RectCorners(const Vec2 tv[3], const Vec2& a, const Vec2& c, double side,
                              std::vector<Vec2>* out) const {
  Tri t;
  if (!MakeTri(tv[0], tv[1], tv[2], &t)) return 0;
  int hits = 0;
  work_ += boxes_.size();
  for (const Box& bx : boxes_) {
    if (!BoxMeetsTri(bx.min.x(), bx.min.y(), bx.max.x(), bx.max.y(), t)) continue;
    ++hits;
    AddCorners(bx.min.x(), bx.min.y(), bx.max.x(), bx.max.y(), t, a, c, side, out);
  }
  return hits;
}

int ObstacleView::GridCorners(const Vec2 tv[3], const Vec2& a, const Vec2& c, double side,
                              std::vector<Vec2>* out) const {
  // In cell units: cell (i, j) is [i, i+1] x [j, j+1].
  Tri t;
  if (!MakeTri(tv[0], tv[1], tv[2], &t)) return 0;
  const OccupancyGrid& g = grid_->grid();
  const int j0 = std::max(0, static_cast<int>(std::floor(t.miny)));
  const int j1 = std::min(g.height - 1, static_cast<int>(std::ceil(t.maxy)) - 1);
  int hits = 0;
  for (int j = j0; j <= j1; ++j) {
    // The x-range of the triangle within the strip y in [j, j+1].
    const double ylo = std::max<double>(j, t.miny), yhi = std::min<double>(j + 1, t.maxy);
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < 3; ++k) {
      const Vec2& p = t.p[k];
      const Vec2& q = t.p[(k + 1) % 3];
      if (p.y() >= ylo && p.y() <= yhi) {
        lo = std::min(lo, p.x());
        hi = std::max(hi, p.x());
      }
      if (p.y() == q.y()) continue;
      for (double y : {ylo, yhi}) {
        if ((y - p.y()) * (y - q.y()) <= 0) {
          const double x = p.x() + (y - p.y()) * (q.x() - p.x()) / (q.y() - p.y());
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
    }
    if (!(lo <= hi)) continue;
    const int i0 = std::max(0, static_cast<int>(std::floor(lo - 1e-9)));
    const int i1 = std::min(g.width - 1, static_cast<int>(std::ceil(hi + 1e-9)) - 1);
    if (i1 < i0) continue;
    const uint8_t* row = g.blocked.data() + static_cast<size_t>(j) * g.width;
    work_ += static_cast<uint64_t>(i1 - i0 + 1);
    int i = i0;
    while (i <= i1) {
      if (row[i] == 0) {
        ++i;
        continue;
      }
      const int r0 = i;
      while (i <= i1 && row[i] != 0) ++i;
      const double x0 = r0, x1 = i, y0 = j, y1 = j + 1;
      if (!BoxMeetsTri(x0, y0, x1, y1, t)) continue;
      ++hits;
      AddCorners(x0, y0, x1, y1, t, a, c, side, out);
    }
  }
  return hits;
}

bool HullChain(const Vec2& a, const Vec2& c, double side, std::vector<Vec2>* points,
               std::vector<Vec2>* chain) {
  std::vector<Vec2>& pts = *points;
  pts.push_back(a);
  pts.push_back(c);
  auto less = [](const Vec2& p, const Vec2& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  };
  std::sort(pts.begin(), pts.end(), less);
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() == 2) return true;  // Only a and c: the chord.
  // Andrew's monotone chain, counter-clockwise, collinear points dropped.
  const size_t n = pts.size();
  std::vector<Vec2> hull(2 * n);
  size_t h = 0;
  for (size_t i = 0; i < n; ++i) {
    while (h >= 2 && Cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  for (size_t i = n - 1, lower = h + 1; i-- > 0;) {
    while (h >= lower && Cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  --h;  // The first point is repeated at the end.
  size_t ia = h, ic = h;
  for (size_t k = 0; k < h; ++k) {
    if (hull[k] == a) ia = k;
    if (hull[k] == c) ic = k;
  }
  if (ia == h || ic == h) return false;
  if (side < 0) {
    // b right of a->c: the counter-clockwise walk from a reaches c on b's side.
    for (size_t k = (ia + 1) % h; k != ic; k = (k + 1) % h) chain->push_back(hull[k]);
  } else {
    const size_t start = chain->size();
    for (size_t k = (ic + 1) % h; k != ia; k = (k + 1) % h) chain->push_back(hull[k]);
    std::reverse(chain->begin() + static_cast<std::ptrdiff_t>(start), chain->end());
  }
  return true;
}

Polyline Dedup(const Polyline& path) {
  Polyline out;
  out.reserve(path.size());
  for (const Vec2& p : path) {
    if (out.empty() || out.back() != p) out.push_back(p);
  }
  return out;
}

bool PullTaut(const ObstacleView& view, const CollisionChecker& checker, bool checked,
              int max_passes, Polyline* path, TautStats* stats) {
  std::vector<Vec2> pts, chain;
  Polyline next;
  for (int pass = 0; pass < max_passes; ++pass) {
    const Polyline& p = *path;
    if (p.size() <= 2) return true;
    ++stats->passes;
    next.clear();
    next.push_back(p[0]);
    bool changed = false;
    for (size_t k = 1; k + 1 < p.size(); ++k) {
      const Vec2& a = next.back();
      const Vec2& b = p[k];
      const Vec2& c = p[k + 1];
      if (b == a || b == c) {
        changed = true;
        continue;
      }
      pts.clear();
      const double area = Cross(a, c, b);
      const int hits = area == 0 ? 0 : view.TriangleCorners(a, b, c, &pts);
      if (hits == 0) {
        // Nothing inside the triangle: the chord replaces a-b-c.
        if (checked) {
          ++stats->collision_checks;
          if (!checker.SegmentFree(a, c)) {
            next.push_back(b);
            continue;
          }
        }
        changed = true;
        continue;
      }
      chain.clear();
      if (pts.empty() || !HullChain(a, c, area > 0 ? 1.0 : -1.0, &pts, &chain) || chain.empty() ||
          (chain.size() == 1 && chain[0] == b)) {
        next.push_back(b);
        continue;
      }
      if (checked) {
        bool ok = true;
        Vec2 prev = a;
        for (size_t m = 0; m <= chain.size() && ok; ++m) {
          const Vec2& q = m < chain.size() ? chain[m] : c;
          ++stats->collision_checks;
          ok = checker.SegmentFree(prev, q);
          prev = q;
        }
        if (!ok) {
          next.push_back(b);
          continue;
        }
      }
      next.insert(next.end(), chain.begin(), chain.end());
      changed = true;
    }
    next.push_back(p.back());
    path->swap(next);
    if (!changed) return true;
  }
  return false;
}

}  // namespace dpnav::internal
