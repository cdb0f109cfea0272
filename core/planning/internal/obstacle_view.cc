#include "core/planning/internal/obstacle_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace dpnav::planning_internal {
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

double SegDist2(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  double t = l2 > 0 ? (q - a).dot(d) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * d - q).squaredNorm();
}

bool NearPath(const Vec2& q, const Polyline& path, double r2) {
  for (size_t k = 1; k < path.size(); ++k) {
    if (SegDist2(q, path[k - 1], path[k]) <= r2) return true;
  }
  return path.size() == 1 && (q - path[0]).squaredNorm() <= r2;
}

// The x-interval of the horizontal line at height y within distance r of the
// segment a-b (the capsule is convex, so this is one interval). False when
// the line misses it.
bool CapsuleRow(const Vec2& a, const Vec2& b, double r, double y, double* lo, double* hi) {
  double l = INFINITY, h = -INFINITY;
  for (const Vec2& e : {a, b}) {
    const double dy = y - e.y();
    if (std::abs(dy) <= r) {
      const double w = std::sqrt(r * r - dy * dy);
      l = std::min(l, e.x() - w);
      h = std::max(h, e.x() + w);
    }
  }
  const Vec2 d = b - a;
  const double len = d.norm();
  if (len > 0) {
    const double ux = d.x() / len, uy = d.y() / len;
    // Along: t = ux (x - ax) + uy (y - ay) in [0, len];
    // across: n = uy (x - ax) - ux (y - ay) in [-r, r].
    double bl = -INFINITY, bh = INFINITY;
    auto clip = [&](double coef, double constant, double mn, double mx) {
      // mn <= coef * x + constant <= mx.
      if (std::abs(coef) < 1e-12) {
        if (constant < mn || constant > mx) bh = -INFINITY;
        return;
      }
      double x0 = (mn - constant) / coef, x1 = (mx - constant) / coef;
      if (x0 > x1) std::swap(x0, x1);
      bl = std::max(bl, x0);
      bh = std::min(bh, x1);
    };
    clip(ux, -ux * a.x() + uy * (y - a.y()), 0, len);
    clip(uy, -uy * a.x() - ux * (y - a.y()), -r, r);
    if (bl <= bh) {
      l = std::min(l, bl);
      h = std::max(h, bh);
    }
  }
  *lo = l;
  *hi = h;
  return l <= h;
}

// Whether a shortest path can bend at the convex grid corner (i, y) whose
// blocked cell lies at quadrant (sx, sy). Not when the corner sits inside a
// staircase: with C the blocked cell and S1, S2 its free neighbours beside
// the corner (S1 across x, S2 across y), the cells P1 = S1 + (0, sy) and
// P2 = S2 + (sx, 0) both blocked leave only the staircase's own direction
// for both tangent segments (steeper ones enter P1 or P2 before any other
// vertex is reached), so the turn cannot wrap C. The argument needs both
// segments to leave the corner's 2 x 2 cells, so corners near the path's
// ends (`sc`, `gc`, in cell units) are always kept.
bool CanBend(const OccupancyGrid& g, int i, int y, int sx, int sy, const Vec2& sc, const Vec2& gc) {
  auto near = [&](const Vec2& e) { return std::abs(e.x() - i) <= 2 && std::abs(e.y() - y) <= 2; };
  if (near(sc) || near(gc)) return true;
  const int ci = sx > 0 ? i : i - 1, cj = sy > 0 ? y : y - 1;  // C.
  const int s1i = ci - sx, s1j = cj;                           // S1.
  const int s2i = ci, s2j = cj - sy;                           // S2.
  return !(g.Blocked(s1i, s1j + sy) && g.Blocked(s2i + sx, s2j));
}

}  // namespace

ObstacleView::ObstacleView(const CollisionChecker& checker) {
  rect_ = dynamic_cast<const RectCollisionChecker*>(&checker);
  if (rect_ == nullptr) grid_ = dynamic_cast<const GridCollisionChecker*>(&checker);
}

void ObstacleView::Focus(const Box& region) {
  if (rect_ == nullptr) return;
  boxes_.clear();
  for (const Box& b : rect_->obstacles()) {
    if (b.max.x() >= region.min.x() && b.min.x() <= region.max.x() && b.max.y() >= region.min.y() &&
        b.min.y() <= region.max.y()) {
      boxes_.push_back(b);
      max_box_width_ = std::max(max_box_width_, b.Width());
    }
  }
  std::sort(boxes_.begin(), boxes_.end(), [](const Box& p, const Box& q) {
    return p.min.x() < q.min.x() ||
           (p.min.x() == q.min.x() &&
            (p.min.y() < q.min.y() ||
             (p.min.y() == q.min.y() &&
              (p.max.x() < q.max.x() || (p.max.x() == q.max.x() && p.max.y() < q.max.y())))));
  });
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
  const auto [first, last] = BoxRange(t.minx, t.maxx);
  for (size_t k = first; k < last; ++k) {
    const Box& bx = boxes_[k];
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
  // The triangle's vertices by y; the long edge v0-v2 bounds one side, the
  // short edges v0-v1 and v1-v2 the other.
  Vec2 v[3] = {t.p[0], t.p[1], t.p[2]};
  std::sort(v, v + 3, [](const Vec2& p, const Vec2& q) { return p.y() < q.y(); });
  const double span02 = v[2].y() - v[0].y(), span01 = v[1].y() - v[0].y();
  const double span12 = v[2].y() - v[1].y();
  const double k02 = span02 > 0 ? (v[2].x() - v[0].x()) / span02 : 0;
  const double k01 = span01 > 0 ? (v[1].x() - v[0].x()) / span01 : 0;
  const double k12 = span12 > 0 ? (v[2].x() - v[1].x()) / span12 : 0;
  auto long_x = [&](double y) { return v[0].x() + (y - v[0].y()) * k02; };
  auto short_x = [&](double y) {
    return y <= v[1].y() ? (span01 > 0 ? v[0].x() + (y - v[0].y()) * k01 : v[1].x())
                         : (span12 > 0 ? v[1].x() + (y - v[1].y()) * k12 : v[1].x());
  };
  for (int j = j0; j <= j1; ++j) {
    // The x-range of the triangle within the strip y in [j, j+1]: both
    // boundaries at the strip's ends, and the middle vertex if inside.
    const double ylo = std::max<double>(j, t.miny), yhi = std::min<double>(j + 1, t.maxy);
    const double a0 = long_x(ylo), a1 = long_x(yhi), b0 = short_x(ylo), b1 = short_x(yhi);
    double lo = std::min({a0, a1, b0, b1}), hi = std::max({a0, a1, b0, b1});
    if (v[1].y() > ylo && v[1].y() < yhi) {
      lo = std::min(lo, v[1].x());
      hi = std::max(hi, v[1].x());
    }
    if (!(lo <= hi)) continue;
    const int i0 = std::max(0, static_cast<int>(std::floor(lo - 1e-9)));
    const int i1 = std::min(g.width - 1, static_cast<int>(std::ceil(hi + 1e-9)) - 1);
    if (i1 < i0) continue;
    const uint8_t* row = g.blocked.data() + static_cast<size_t>(j) * g.width;
    int i = i0;
    while (i <= i1) {
      if (row[i] == 0) {
        // Skip free cells a word at a time.
        uint64_t w8;
        while (i + 8 <= i1 + 1 && (std::memcpy(&w8, row + i, 8), w8 == 0)) i += 8;
        while (i <= i1 && row[i] == 0) ++i;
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

void ObstacleView::CornersNearPath(const Polyline& path, double radius, double bound,
                                   std::vector<Corner>* out) const {
  if (path.empty()) return;
  if (grid_ != nullptr) {
    GridCornersNearPath(path, radius, bound, out);
    return;
  }
  if (rect_ == nullptr) return;
  const Vec2& s = path.front();
  const Vec2& g = path.back();
  Box region{path[0], path[0]};
  for (const Vec2& p : path) {
    region.min = region.min.cwiseMin(p);
    region.max = region.max.cwiseMax(p);
  }
  region = region.Grown(radius);
  const double r2 = radius * radius;
  const auto [first, last] = BoxRange(region.min.x(), region.max.x());
  for (size_t k = first; k < last; ++k) {
    const Box& b = boxes_[k];
    if (b.max.x() < region.min.x() || b.max.y() < region.min.y() || b.min.y() > region.max.y()) {
      continue;
    }
    const Corner corners[4] = {{b.min, 1, 1},
                               {Vec2(b.max.x(), b.min.y()), -1, 1},
                               {Vec2(b.min.x(), b.max.y()), 1, -1},
                               {b.max, -1, -1}};
    for (const Corner& k : corners) {
      if ((k.p - s).norm() + (k.p - g).norm() >= bound) continue;
      if (!NearPath(k.p, path, r2)) continue;
      if (!rect_->PointFree(k.p)) continue;
      out->push_back(k);
    }
  }
}

void ObstacleView::GridCornersNearPath(const Polyline& path, double radius, double bound,
                                       std::vector<Corner>* out) const {
  const OccupancyGrid& g = grid_->grid();
  const double inv = 1.0 / g.resolution;
  const double r = radius * inv;
  const int W = g.width, H = g.height;
  std::vector<uint64_t> keys;
  Polyline cells;
  cells.reserve(path.size());
  for (const Vec2& p : path) cells.push_back((p - g.origin) * inv);
  for (size_t k = 0; k + 1 < cells.size() || (cells.size() == 1 && k == 0); ++k) {
    const Vec2& a = cells[k];
    const Vec2& b = k + 1 < cells.size() ? cells[k + 1] : cells[k];
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min(a.y(), b.y()) - r)));
    const int y1 = std::min(H, static_cast<int>(std::floor(std::max(a.y(), b.y()) + r)));
    for (int y = y0; y <= y1; ++y) {
      double lo, hi;
      if (!CapsuleRow(a, b, r, y, &lo, &hi)) continue;
      const int i0 = std::max(0, static_cast<int>(std::ceil(lo)));
      const int i1 = std::min(W, static_cast<int>(std::floor(hi)));
      for (int i = i0; i <= i1; ++i) {
        const int n =
            g.Blocked(i - 1, y - 1) + g.Blocked(i, y - 1) + g.Blocked(i - 1, y) + g.Blocked(i, y);
        if (n == 1) keys.push_back(static_cast<uint64_t>(y) * (W + 1) + i);
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const Vec2& s = path.front();
  const Vec2& t = path.back();
  for (uint64_t key : keys) {
    const int i = static_cast<int>(key % (W + 1)), y = static_cast<int>(key / (W + 1));
    Corner c;
    c.p = g.origin + Vec2(i, y) * g.resolution;
    if ((c.p - s).norm() + (c.p - t).norm() >= bound) continue;
    c.sx = g.Blocked(i, y - 1) || g.Blocked(i, y) ? 1 : -1;
    c.sy = g.Blocked(i - 1, y) || g.Blocked(i, y) ? 1 : -1;
    if (CanBend(g, i, y, c.sx, c.sy, cells.front(), cells.back())) out->push_back(c);
  }
}

std::pair<size_t, size_t> ObstacleView::BoxRange(double x0, double x1) const {
  // Boxes with min.x in [x0 - max width, x1]: every box meeting [x0, x1].
  auto lo = std::lower_bound(boxes_.begin(), boxes_.end(), x0 - max_box_width_,
                             [](const Box& b, double x) { return b.min.x() < x; });
  auto hi =
      std::upper_bound(lo, boxes_.end(), x1, [](double x, const Box& b) { return x < b.min.x(); });
  return {static_cast<size_t>(lo - boxes_.begin()), static_cast<size_t>(hi - boxes_.begin())};
}

namespace {

// The ellipse |p - s| + |p - g| < bound as a quadratic form, to intersect it
// with horizontal lines.
struct Ellipse {
  Vec2 c, e1, e2;
  double ia2 = 0, ib2 = 0;  // 1 / a^2, 1 / b^2.
  bool ok = false;

  Ellipse(const Vec2& s, const Vec2& g, double bound) {
    c = 0.5 * (s + g);
    const double a = 0.5 * bound, f = 0.5 * (g - s).norm();
    if (!(a > f)) return;
    e1 = f > 0 ? Vec2((g - s) / (2 * f)) : Vec2(1, 0);
    e2 = Vec2(-e1.y(), e1.x());
    ia2 = 1 / (a * a);
    ib2 = 1 / (a * a - f * f);
    ok = true;
  }
  // The x-interval of the ellipse on the line at height y (false: misses).
  bool Row(double y, double* lo, double* hi) const {
    const double dy = y - c.y();
    const double A = e1.x() * e1.x() * ia2 + e2.x() * e2.x() * ib2;
    const double B = 2 * dy * (e1.x() * e1.y() * ia2 + e2.x() * e2.y() * ib2);
    const double C = dy * dy * (e1.y() * e1.y() * ia2 + e2.y() * e2.y() * ib2) - 1;
    const double disc = B * B - 4 * A * C;
    if (!(disc > 0)) return false;
    const double r = std::sqrt(disc);
    *lo = c.x() + (-B - r) / (2 * A);
    *hi = c.x() + (-B + r) / (2 * A);
    return true;
  }
  double MinY() const { return c.y() - std::sqrt(e1.y() * e1.y() / ia2 + e2.y() * e2.y() / ib2); }
  double MaxY() const { return c.y() + std::sqrt(e1.y() * e1.y() / ia2 + e2.y() * e2.y() / ib2); }
  double MinX() const { return c.x() - std::sqrt(e1.x() * e1.x() / ia2 + e2.x() * e2.x() / ib2); }
  double MaxX() const { return c.x() + std::sqrt(e1.x() * e1.x() / ia2 + e2.x() * e2.x() / ib2); }
};

}  // namespace

Box EllipseBounds(const Vec2& s, const Vec2& g, double bound) {
  const Ellipse e(s, g, bound);
  if (!e.ok) return Box{s.cwiseMin(g), s.cwiseMax(g)};
  return Box{Vec2(e.MinX(), e.MinY()), Vec2(e.MaxX(), e.MaxY())};
}

void ObstacleView::CornersInEllipse(const Vec2& s, const Vec2& g, double bound,
                                    std::vector<Corner>* out) const {
  if (grid_ != nullptr) {
    GridCornersInEllipse(s, g, bound, out);
    return;
  }
  if (rect_ == nullptr) return;
  const Box region = EllipseBounds(s, g, bound);
  const auto [first, last] = BoxRange(region.min.x(), region.max.x());
  for (size_t k = first; k < last; ++k) {
    const Box& b = boxes_[k];
    if (b.max.x() < region.min.x() || b.max.y() < region.min.y() || b.min.y() > region.max.y()) {
      continue;
    }
    const Corner corners[4] = {{b.min, 1, 1},
                               {Vec2(b.max.x(), b.min.y()), -1, 1},
                               {Vec2(b.min.x(), b.max.y()), 1, -1},
                               {b.max, -1, -1}};
    for (const Corner& q : corners) {
      if ((q.p - s).norm() + (q.p - g).norm() >= bound) continue;
      if (!rect_->PointFree(q.p)) continue;
      out->push_back(q);
    }
  }
}

void ObstacleView::GridCornersInEllipse(const Vec2& s, const Vec2& g, double bound,
                                        std::vector<Corner>* out) const {
  const OccupancyGrid& grid = grid_->grid();
  const double inv = 1.0 / grid.resolution;
  const Vec2 sc = (s - grid.origin) * inv, gc = (g - grid.origin) * inv;
  const Ellipse e(sc, gc, bound * inv);
  if (!e.ok) return;
  const int W = grid.width, H = grid.height;
  const int y0 = std::max(0, static_cast<int>(std::ceil(e.MinY())));
  const int y1 = std::min(H, static_cast<int>(std::floor(e.MaxY())));
  const uint8_t* cells = grid.blocked.data();
  for (int y = y0; y <= y1; ++y) {
    double lo, hi;
    if (!e.Row(y, &lo, &hi)) continue;
    const int i0 = std::max(0, static_cast<int>(std::ceil(lo)));
    const int i1 = std::min(W, static_cast<int>(std::floor(hi)));
    if (i1 < i0) continue;
    // Vertex (i, y) sits between cell rows y - 1 (below) and y (above). A
    // convex corner needs a change of state along one of the two rows at i,
    // so stretches of 8 vertices without one are skipped a word at a time.
    const uint8_t* below = y > 0 ? cells + static_cast<size_t>(y - 1) * W : nullptr;
    const uint8_t* above = y < H ? cells + static_cast<size_t>(y) * W : nullptr;
    auto blocked = [&](const uint8_t* row, int i) {
      return row == nullptr || i < 0 || i >= W || row[i] != 0;
    };
    auto no_change8 = [&](const uint8_t* row, int i) {
      // Cells i-1 .. i+7 of `row` all equal (needs 1 <= i and i + 7 < W).
      if (row == nullptr) return true;
      uint64_t p, q;
      std::memcpy(&p, row + i - 1, 8);
      std::memcpy(&q, row + i, 8);
      return p == q;
    };
    int i = i0;
    while (i <= i1) {
      if (i >= 1 && i + 8 <= i1 && i + 7 < W && no_change8(below, i) && no_change8(above, i)) {
        i += 8;
        continue;
      }
      const bool bl = blocked(below, i - 1), br = blocked(below, i);
      const bool al = blocked(above, i - 1), ar = blocked(above, i);
      if (bl + br + al + ar == 1) {
        Corner q;
        q.p = grid.origin + Vec2(i, y) * grid.resolution;
        if ((q.p - s).norm() + (q.p - g).norm() < bound) {
          q.sx = br || ar ? 1 : -1;
          q.sy = al || ar ? 1 : -1;
          if (CanBend(grid, i, y, q.sx, q.sy, sc, gc)) out->push_back(q);
        }
      }
      ++i;
    }
  }
}

int ObstacleView::BlockingBox(const Vec2& a, const Vec2& b) const {
  if (rect_ == nullptr) return -1;
  const double lx = std::min(a.x(), b.x()), hx = std::max(a.x(), b.x());
  const double ly = std::min(a.y(), b.y()), hy = std::max(a.y(), b.y());
  const auto [first, last] = BoxRange(lx, hx);
  for (size_t k = first; k < last; ++k) {
    const Box& bx = boxes_[k];
    if (bx.max.x() <= lx || bx.max.y() <= ly || bx.min.y() >= hy) continue;
    if (SegmentEntersOpenBox(a, b, bx)) return static_cast<int>(k);
  }
  return -1;
}

Box ObstacleView::RunBox(int i, int j) const {
  const OccupancyGrid& g = grid_->grid();
  constexpr int kCap = 64;
  int l = i, r = i, d = j, u = j;
  while (i - l < kCap && l > 0 && g.Blocked(l - 1, j)) --l;
  while (r - i < kCap && r + 1 < g.width && g.Blocked(r + 1, j)) ++r;
  while (j - d < kCap && d > 0 && g.Blocked(i, d - 1)) --d;
  while (u - j < kCap && u + 1 < g.height && g.Blocked(i, u + 1)) ++u;
  Box cells =
      r - l >= u - d ? Box{Vec2(l, j), Vec2(r + 1, j + 1)} : Box{Vec2(i, d), Vec2(i + 1, u + 1)};
  // Shrunk by a hair so rounding can never make it reach a free point.
  const double eps = 1e-9;
  return Box{g.origin + (cells.min + Vec2(eps, eps)) * g.resolution,
             g.origin + (cells.max - Vec2(eps, eps)) * g.resolution};
}

bool ObstacleView::SegmentFree(const Vec2& a, const Vec2& b, Box* blocker, bool* found) const {
  if (found != nullptr) *found = false;
  if (rect_ != nullptr) {
    if (rect_->SegmentFree(a, b)) return true;
    if (blocker != nullptr) {
      const int k = BlockingBox(a, b);
      if (k >= 0) {
        *blocker = boxes_[static_cast<size_t>(k)];
        if (found != nullptr) *found = true;
      }
    }
    return false;
  }
  if (grid_ == nullptr) return false;
  if (grid_->SegmentFree(a, b)) return true;
  if (blocker != nullptr) {
    // A blocked cell whose interior holds a point of the segment: samples
    // about every half cell (a blocked segment may also be blocked only at a
    // vertex or along a line; then none is reported).
    const OccupancyGrid& g = grid_->grid();
    const double inv = 1.0 / g.resolution;
    const Vec2 ua = (a - g.origin) * inv, d = (b - a) * inv;
    const int samples = std::min(4096, 2 * static_cast<int>(std::abs(d.x()) + std::abs(d.y())) + 2);
    const uint8_t* cells = g.blocked.data();
    for (int k = 0; k < samples; ++k) {
      const double t = (k + 0.5) / samples;
      const double u = ua.x() + d.x() * t, v = ua.y() + d.y() * t;
      if (!(u > 0 && v > 0 && u < g.width && v < g.height)) continue;
      const int i = static_cast<int>(u), j = static_cast<int>(v);
      if (u - i < 1e-6 || i + 1 - u < 1e-6 || v - j < 1e-6 || j + 1 - v < 1e-6) continue;
      if (cells[static_cast<size_t>(j) * g.width + i] != 0) {
        *blocker = RunBox(i, j);
        if (found != nullptr) *found = true;
        break;
      }
    }
  }
  return false;
}

bool ObstacleView::SurelyBlocked(const Vec2& a, const Vec2& b, Box* blocker) const {
  if (grid_ == nullptr) return false;
  const OccupancyGrid& g = grid_->grid();
  const double inv = 1.0 / g.resolution;
  const Vec2 ua = (a - g.origin) * inv, d = (b - a) * inv;
  // Sample points in the order 1/2, 1/4, 3/4, 1/8, ... (most blocked
  // segments are blocked well inside), at most about one per cell.
  const double cells_long = std::abs(d.x()) + std::abs(d.y());
  const int levels = cells_long < 3 ? 1 : cells_long < 7 ? 2 : cells_long < 15 ? 3 : 4;
  const uint8_t* cells = g.blocked.data();
  for (int level = 1; level <= levels; ++level) {
    const int parts = 1 << level;
    const double step = 1.0 / parts;
    for (int k = 1; k < parts; k += 2) {
      const double t = k * step;
      const double u = ua.x() + d.x() * t, v = ua.y() + d.y() * t;
      if (!(u > 0 && v > 0 && u < g.width && v < g.height)) continue;
      const int i = static_cast<int>(u), j = static_cast<int>(v);
      // Only points clearly inside a cell count (not on its boundary).
      if (u - i < 1e-6 || i + 1 - u < 1e-6 || v - j < 1e-6 || j + 1 - v < 1e-6) continue;
      if (cells[static_cast<size_t>(j) * g.width + i] != 0) {
        if (blocker != nullptr) *blocker = RunBox(i, j);
        return true;
      }
    }
  }
  return false;
}

}  // namespace dpnav::planning_internal
