#include "core/planning/collision.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>

namespace dpnav {
namespace {

// Tolerance, in cell units, for deciding that a coordinate lies on a grid line.
constexpr double kLineEps = 1e-9;

// floor for cell coordinates (>= -1) by integer conversion: std::floor and
// std::round are library calls on x86-64 without SSE4.1, and these run in the
// innermost loop of every grid segment test.
inline double FloorCell(double v) {
  const double t = static_cast<double>(static_cast<int64_t>(v));
  return t > v ? t - 1 : t;
}

// Rounds to the nearest integer (callers only use *rounded when v is within
// kLineEps of it, where every rounding rule agrees).
inline bool NearInteger(double v, double* rounded) {
  const double r = FloorCell(v + 0.5);
  *rounded = r;
  return std::abs(v - r) <= kLineEps;
}

// Clearly inside a cell along this axis: more than kNear from either line.
// Such a coordinate is never within kLineEps of a line, so the point rule
// reduces to a cell lookup.
constexpr double kNear = 1e-6;
inline bool OffLines(double v) {
  const double f = FloorCell(v);
  return v - f > kNear && f + 1 - v > kNear;
}

}  // namespace

bool CollisionChecker::PathFree(const Polyline& path) const {
  if (path.empty()) return false;
  if (path.size() == 1) return PointFree(path[0]);
  return FirstBlockedSegment(path) < 0;
}

int CollisionChecker::FirstBlockedSegment(const Polyline& path) const {
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    if (!SegmentFree(path[i], path[i + 1])) return static_cast<int>(i);
  }
  return -1;
}

// ---------------------------------------------------------------------------
// Rectangle worlds.

namespace {

// The bucket of coordinate v. Clamped as doubles before the cast: an obstacle
// grown by a huge robot radius reaches far outside the world, past int (found
// by fuzzing).
int BucketOf(double v, double step, int n) {
  return static_cast<int>(std::clamp(std::floor(v / step), 0.0, n - 1.0));
}

// Relative slack for "the segment passes through this blocked corner": a
// segment that misses a pinch by rounding error alone is treated as passing
// through it (it would scrape both boxes anyway).
constexpr double kOnSegmentRel = 1e-14;

// The line of a box edge: x_across = c, running along `along` over [lo, hi].
struct EdgeLine {
  int across, along;
  double c, lo, hi;
};

// Merges the closed intervals *intervals (sorted here) that overlap or touch;
// each merged run's open interior, within the edge's open extent, is a seam.
void AppendSeams(const EdgeLine& edge, std::vector<std::pair<double, double>>* intervals,
                 std::vector<Box>* seams) {
  std::vector<std::pair<double, double>>& cover = *intervals;
  std::sort(cover.begin(), cover.end());
  size_t r = 0;
  while (r < cover.size()) {
    double run_lo = cover[r].first, run_hi = cover[r].second;
    for (++r; r < cover.size() && cover[r].first <= run_hi; ++r) {
      run_hi = std::max(run_hi, cover[r].second);
    }
    const double s_lo = std::max(run_lo, edge.lo), s_hi = std::min(run_hi, edge.hi);
    if (s_lo >= s_hi) continue;
    Box seam;
    seam.min[edge.across] = seam.max[edge.across] = edge.c;
    seam.min[edge.along] = s_lo;
    seam.max[edge.along] = s_hi;
    seams->push_back(seam);
  }
}

void DropDuplicateBoxes(std::vector<Box>* boxes) {
  auto less = [](const Box& x, const Box& y) {
    return std::tie(x.min.x(), x.min.y(), x.max.x(), x.max.y()) <
           std::tie(y.min.x(), y.min.y(), y.max.x(), y.max.y());
  };
  auto same = [](const Box& x, const Box& y) { return x.min == y.min && x.max == y.max; };
  std::sort(boxes->begin(), boxes->end(), less);
  boxes->erase(std::unique(boxes->begin(), boxes->end(), same), boxes->end());
}

// The boxes' corners that lie in the map, sorted, each once.
std::vector<Vec2> BoxCornersInMap(const std::vector<Box>& boxes, const Box& map_bounds) {
  std::vector<Vec2> corners;
  corners.reserve(boxes.size() * 4);
  for (const Box& b : boxes) {
    for (const Vec2& c : {b.min, Vec2(b.max.x(), b.min.y()), b.max, Vec2(b.min.x(), b.max.y())}) {
      if (map_bounds.ContainsClosed(c)) corners.push_back(c);
    }
  }
  auto vless = [](const Vec2& x, const Vec2& y) {
    return x.x() < y.x() || (x.x() == y.x() && x.y() < y.y());
  };
  std::sort(corners.begin(), corners.end(), vless);
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  return corners;
}

}  // namespace

RectCollisionChecker::RectCollisionChecker(const RectWorld& world)
    : CollisionChecker(Box{world.origin, world.origin + Vec2(world.width, world.height)}),
      origin_(world.origin) {
  for (const Box& b : world.obstacles) {
    // Degenerate boxes have no interior and never block.
    if (b.Width() > 0 && b.Height() > 0) obstacles_.push_back(b);
  }
  // About two obstacles per bucket, and buckets no smaller than a typical box.
  const double w = std::max(world.width, 1e-9), h = std::max(world.height, 1e-9);
  const int n = std::max<int>(1, static_cast<int>(obstacles_.size()));
  int side = std::clamp(static_cast<int>(std::sqrt(n / 2.0)) + 1, 1, 256);
  nx_ = side;
  ny_ = std::clamp(static_cast<int>(std::round(side * h / w)), 1, 256);
  bucket_w_ = w / nx_;
  bucket_h_ = h / ny_;
  boxes_ = Index(obstacles_, 0.0);
  FindSeamsAndCorners();
  // Features are registered with a margin of a millionth of a bucket so the
  // segment walk, which rounds at bucket boundaries, cannot step past one.
  std::vector<Box> features = seams_;
  for (const Vec2& c : blocked_corners_) features.push_back(Box{c, c});
  features_ = Index(features, 1e-6);
}

void RectCollisionChecker::ForBuckets(const Vec2& lo, const Vec2& hi, double margin,
                                      const std::function<void(size_t)>& f) const {
  const int i0 = BucketOf(lo.x() - origin_.x() - margin * bucket_w_, bucket_w_, nx_);
  const int i1 = BucketOf(hi.x() - origin_.x() + margin * bucket_w_, bucket_w_, nx_);
  const int j0 = BucketOf(lo.y() - origin_.y() - margin * bucket_h_, bucket_h_, ny_);
  const int j1 = BucketOf(hi.y() - origin_.y() + margin * bucket_h_, bucket_h_, ny_);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) f(static_cast<size_t>(j) * nx_ + i);
}

RectCollisionChecker::Buckets RectCollisionChecker::Index(const std::vector<Box>& boxes,
                                                          double margin) const {
  std::vector<std::vector<uint32_t>> lists(static_cast<size_t>(nx_) * ny_);
  for (uint32_t k = 0; k < boxes.size(); ++k) {
    ForBuckets(boxes[k].min, boxes[k].max, margin, [&](size_t b) { lists[b].push_back(k); });
  }
  Buckets out;
  out.start.reserve(lists.size() + 1);
  out.start.push_back(0);
  for (const auto& l : lists) {
    out.items.insert(out.items.end(), l.begin(), l.end());
    out.start.push_back(static_cast<uint32_t>(out.items.size()));
  }
  return out;
}

// A seam lies on a box edge: the box covers one side of it, so the edge's
// open part is interior exactly where the other side is covered too, by
// boxes that reach across the edge's line (or by the map's outside). Near a
// point of the line, the other side is covered exactly when the point is
// interior to the union of those boxes' closed extents along the line. Box
// corners are settled one by one from the quadrants the boxes (and the
// outside) cover around them: all four (interior) or two diagonal ones (a
// pinch) block the corner.
void RectCollisionChecker::FindSeamsAndCorners() {
  std::vector<uint32_t> seen(obstacles_.size(), 0);
  uint32_t stamp = 0;
  std::vector<std::pair<double, double>> cover;
  for (uint32_t k = 0; k < obstacles_.size(); ++k) {
    const Box& b = obstacles_[k];
    // axis 0: the vertical edges (x = const, running along y); axis 1: horizontal.
    for (int axis = 0; axis < 2; ++axis) {
      const int across = axis == 0 ? 0 : 1, along = 1 - across;
      for (int side = 0; side < 2; ++side) {
        // side 0: the low edge (the box lies on its high side); 1: the high edge.
        const double c = side == 0 ? b.min[across] : b.max[across];
        const double first = bounds().min[across], last = bounds().max[across];
        if (c < first || c > last) continue;  // Outside the map: nothing to decide.
        const double lo = b.min[along], hi = b.max[along];
        cover.clear();
        // The outside of the map covers the far side of an edge on the border.
        if ((side == 0 && c <= first) || (side == 1 && c >= last)) {
          cover.emplace_back(-INFINITY, INFINITY);
        } else {
          ++stamp;
          Vec2 elo = b.min, ehi = b.max;
          elo[across] = ehi[across] = c;
          ForBuckets(elo, ehi, 0.0, [&](size_t bk) {
            for (uint32_t t = boxes_.start[bk]; t < boxes_.start[bk + 1]; ++t) {
              const uint32_t o = boxes_.items[t];
              if (seen[o] == stamp) continue;
              seen[o] = stamp;
              const Box& ob = obstacles_[o];
              // Reaches across to the far side of the line x_across = c.
              const bool reaches = side == 0 ? (ob.min[across] < c && c <= ob.max[across])
                                             : (ob.min[across] <= c && c < ob.max[across]);
              if (!reaches || ob.max[along] < lo || ob.min[along] > hi) continue;
              cover.emplace_back(ob.min[along], ob.max[along]);
            }
          });
        }
        if (cover.empty()) continue;
        AppendSeams(EdgeLine{across, along, c, lo, hi}, &cover, &seams_);
      }
    }
  }
  // Duplicates (both boxes of a shared edge report it) and overlaps are
  // harmless for the tests; drop the exact duplicates to keep the index small.
  DropDuplicateBoxes(&seams_);

  const std::vector<Vec2> corners = BoxCornersInMap(obstacles_, bounds());
  const Box& in = bounds();
  const Box outside[4] = {
      Box{Vec2(-INFINITY, -INFINITY), Vec2(in.min.x(), INFINITY)},
      Box{Vec2(in.max.x(), -INFINITY), Vec2(INFINITY, INFINITY)},
      Box{Vec2(-INFINITY, -INFINITY), Vec2(INFINITY, in.min.y())},
      Box{Vec2(-INFINITY, in.max.y()), Vec2(INFINITY, INFINITY)},
  };
  for (const Vec2& c : corners) {
    const uint8_t q = CoveredQuadrants(c, outside);
    if (q == 0xF || q == 0x5 || q == 0xA) blocked_corners_.push_back(c);
  }
}

uint8_t RectCollisionChecker::CoveredQuadrants(const Vec2& p, const Box (&outside)[4]) const {
  // Quadrant k: 0 = +x+y, 1 = -x+y, 2 = -x-y, 3 = +x-y.
  uint8_t q = 0;
  auto add = [&](const Box& box) {
    if (!box.ContainsClosed(p)) return;
    const bool left = box.min.x() < p.x(), right = p.x() < box.max.x();
    const bool below = box.min.y() < p.y(), above = p.y() < box.max.y();
    q |= static_cast<uint8_t>((right && above ? 1 : 0) | (left && above ? 2 : 0) |
                              (left && below ? 4 : 0) | (right && below ? 8 : 0));
  };
  for (const Box& o : outside) add(o);
  const size_t bk = static_cast<size_t>(BucketOf(p.y() - origin_.y(), bucket_h_, ny_)) * nx_ +
                    BucketOf(p.x() - origin_.x(), bucket_w_, nx_);
  for (uint32_t t = boxes_.start[bk]; t < boxes_.start[bk + 1]; ++t)
    add(obstacles_[boxes_.items[t]]);
  return q;
}

size_t RectCollisionChecker::BytesHeld() const {
  return obstacles_.capacity() * sizeof(Box) + seams_.capacity() * sizeof(Box) +
         blocked_corners_.capacity() * sizeof(Vec2) +
         (boxes_.start.capacity() + boxes_.items.capacity() + features_.start.capacity() +
          features_.items.capacity()) *
             sizeof(uint32_t);
}

bool RectCollisionChecker::PointFree(const Vec2& p) const {
  if (!Inside(p)) return false;
  const size_t b = static_cast<size_t>(BucketOf(p.y() - origin_.y(), bucket_h_, ny_)) * nx_ +
                   BucketOf(p.x() - origin_.x(), bucket_w_, nx_);
  for (uint32_t k = boxes_.start[b]; k < boxes_.start[b + 1]; ++k) {
    if (obstacles_[boxes_.items[k]].ContainsOpen(p)) return false;
  }
  for (uint32_t k = features_.start[b]; k < features_.start[b + 1]; ++k) {
    if (MeetsFeature(p, p, features_.items[k])) return false;
  }
  return true;
}

bool RectCollisionChecker::MeetsFeature(const Vec2& a, const Vec2& b, uint32_t feature) const {
  if (feature >= seams_.size()) {
    const Vec2& c = blocked_corners_[feature - seams_.size()];
    if (c.x() < std::min(a.x(), b.x()) || c.x() > std::max(a.x(), b.x()) ||
        c.y() < std::min(a.y(), b.y()) || c.y() > std::max(a.y(), b.y())) {
      return false;
    }
    if (c == a || c == b) return true;
    const Vec2 d = b - a;
    return std::abs(Cross(a, b, c)) <=
           kOnSegmentRel * d.norm() * std::max((c - a).norm(), (c - b).norm());
  }
  const Box& s = seams_[feature];
  const int across = s.min.x() == s.max.x() ? 0 : 1, along = 1 - across;
  const double c = s.min[across];
  const double a0 = a[across], b0 = b[across];
  if (c < std::min(a0, b0) || c > std::max(a0, b0)) return false;
  if (a0 == b0) {  // Along the seam's line: overlap with its open extent.
    return std::max(a[along], b[along]) > s.min[along] &&
           std::min(a[along], b[along]) < s.max[along];
  }
  // Where the segment crosses the line (endpoints on it exactly as given).
  const double t = a0 == c   ? a[along]
                   : b0 == c ? b[along]
                             : a[along] + (c - a0) * (b[along] - a[along]) / (b0 - a0);
  return s.min[along] < t && t < s.max[along];
}

bool RectCollisionChecker::SegmentFree(const Vec2& a, const Vec2& b) const {
  if (!Inside(a) || !Inside(b)) return false;
  if (a == b) return PointFree(a);
  // Walk the buckets along the segment. Any part of positive length inside an
  // obstacle lies, in part, within one bucket interval, and the obstacle is
  // listed in every bucket its closed box meets; seams and blocked corners are
  // listed in every bucket they come near.
  const double ua = (a.x() - origin_.x()) / bucket_w_, va = (a.y() - origin_.y()) / bucket_h_;
  const double ub = (b.x() - origin_.x()) / bucket_w_, vb = (b.y() - origin_.y()) / bucket_h_;
  const double du = ub - ua, dv = vb - va;
  int i = std::clamp(static_cast<int>(std::floor(ua)), 0, nx_ - 1);
  int j = std::clamp(static_cast<int>(std::floor(va)), 0, ny_ - 1);
  const int iend = std::clamp(static_cast<int>(std::floor(ub)), 0, nx_ - 1);
  const int jend = std::clamp(static_cast<int>(std::floor(vb)), 0, ny_ - 1);
  const int si = du > 0 ? 1 : -1, sj = dv > 0 ? 1 : -1;
  const double inv_du = du != 0 ? 1.0 / std::abs(du) : INFINITY;
  const double inv_dv = dv != 0 ? 1.0 / std::abs(dv) : INFINITY;
  double tmax_u = du > 0 ? (i + 1 - ua) * inv_du : du < 0 ? (ua - i) * inv_du : INFINITY;
  double tmax_v = dv > 0 ? (j + 1 - va) * inv_dv : dv < 0 ? (va - j) * inv_dv : INFINITY;
  const int max_steps = nx_ + ny_ + 4;
  for (int step = 0; step < max_steps; ++step) {
    size_t bk = static_cast<size_t>(j) * nx_ + i;
    for (uint32_t k = boxes_.start[bk]; k < boxes_.start[bk + 1]; ++k) {
      if (SegmentEntersOpenBox(a, b, obstacles_[boxes_.items[k]])) return false;
    }
    for (uint32_t k = features_.start[bk]; k < features_.start[bk + 1]; ++k) {
      if (MeetsFeature(a, b, features_.items[k])) return false;
    }
    if (i == iend && j == jend) break;
    if (tmax_u < tmax_v) {
      i += si;
      tmax_u += inv_du;
    } else {
      j += sj;
      tmax_v += inv_dv;
    }
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) break;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Occupancy grids.

GridCollisionChecker::GridCollisionChecker(const OccupancyGrid& grid)
    : CollisionChecker(Box{grid.origin, grid.origin + Vec2(grid.width * grid.resolution,
                                                           grid.height * grid.resolution)}),
      grid_(grid) {}

size_t GridCollisionChecker::BytesHeld() const { return grid_.blocked.capacity(); }

bool GridCollisionChecker::VertexFree(int i, int j) const {
  // The four cells around vertex (i, j): (i-1, j-1), (i, j-1), (i-1, j), (i, j).
  const bool a = Blocked(i - 1, j - 1), b = Blocked(i, j - 1);
  const bool c = Blocked(i - 1, j), d = Blocked(i, j);
  if (a && b && c && d) return false;    // Inside the obstacle.
  if (a && d && !b && !c) return false;  // Diagonal pinch.
  if (b && c && !a && !d) return false;  // Diagonal pinch.
  return true;
}

bool GridCollisionChecker::PointFreeCells(double u, double v) const {
  if (!(u >= -kLineEps && v >= -kLineEps && u <= grid_.width + kLineEps &&
        v <= grid_.height + kLineEps)) {
    return false;
  }
  double ru, rv;
  const bool on_x = NearInteger(u, &ru), on_y = NearInteger(v, &rv);
  if (on_x && on_y) return VertexFree(static_cast<int>(ru), static_cast<int>(rv));
  if (on_x) {
    int i = static_cast<int>(ru), j = static_cast<int>(FloorCell(v));
    return !(Blocked(i - 1, j) && Blocked(i, j));
  }
  if (on_y) {
    int i = static_cast<int>(FloorCell(u)), j = static_cast<int>(rv);
    return !(Blocked(i, j - 1) && Blocked(i, j));
  }
  return !Blocked(static_cast<int>(FloorCell(u)), static_cast<int>(FloorCell(v)));
}

bool GridCollisionChecker::PointFree(const Vec2& p) const {
  if (!Inside(p)) return false;
  const Vec2 q = (p - grid_.origin) / grid_.resolution;
  return PointFreeCells(q.x(), q.y());
}

bool GridCollisionChecker::SegmentFree(const Vec2& a, const Vec2& b) const {
  if (!Inside(a) || !Inside(b)) return false;
  const Vec2 qa = (a - grid_.origin) / grid_.resolution;
  const Vec2 qb = (b - grid_.origin) / grid_.resolution;
  if (!PointFreeCells(qa.x(), qa.y()) || !PointFreeCells(qb.x(), qb.y())) return false;
  const double du = qb.x() - qa.x(), dv = qb.y() - qa.y();
  if (std::abs(du) <= kLineEps && std::abs(dv) <= kLineEps) return true;

  // Parameters where the segment crosses vertical (x = integer) and horizontal
  // lines, merged in order. Between two consecutive events the segment lies in
  // one cell (or runs along one grid line); at each event it is at a point on a
  // line, possibly a vertex. The open piece between two events is tested at
  // its middle and each event at itself, by the point rule. Two shortcuts
  // give the same answers faster: a test point clearly off every line is a
  // plain cell lookup, and a crossing of one line with the other coordinate
  // clearly off the lines needs no test at all (the point rule there asks
  // whether both cells beside it are blocked, and they are the cells of the
  // pieces before and after it, which are tested anyway).
  const int sx = du > 0 ? 1 : -1, sy = dv > 0 ? 1 : -1;
  const bool moves_x = std::abs(du) > kLineEps, moves_y = std::abs(dv) > kLineEps;
  auto ceil_cell = [](double v) {
    const double f = FloorCell(v);
    return f < v ? f + 1 : f;
  };
  double next_x =
      moves_x ? (du > 0 ? FloorCell(qa.x() + kLineEps) + 1 : ceil_cell(qa.x() - kLineEps) - 1) : 0;
  double next_y =
      moves_y ? (dv > 0 ? FloorCell(qa.y() + kLineEps) + 1 : ceil_cell(qa.y() - kLineEps) - 1) : 0;
  const uint8_t* cells = grid_.blocked.data();
  const int width = grid_.width, height = grid_.height;
  double t_prev = 0.0;
  double tx = moves_x ? (next_x - qa.x()) / du : INFINITY;
  double ty = moves_y ? (next_y - qa.y()) / dv : INFINITY;
  while (true) {
    const double t_next = std::min({tx, ty, 1.0});
    // The open piece (t_prev, t_next): test the cell (or line) at its middle.
    if (t_next > t_prev) {
      const double tm = 0.5 * (t_prev + t_next);
      const double u = qa.x() + du * tm, v = qa.y() + dv * tm;
      if (OffLines(u) && OffLines(v)) {
        // u, v > kNear here (the points lie in the map), so the conversion floors.
        const int i = static_cast<int>(u), j = static_cast<int>(v);
        if (i >= width || j >= height || cells[static_cast<size_t>(j) * width + i] != 0) {
          return false;
        }
      } else if (!PointFreeCells(u, v)) {
        return false;
      }
    }
    if (t_next >= 1.0) break;
    // The event point itself (vertices matter: diagonal pinches).
    const bool cross_x = tx <= t_next + 1e-15, cross_y = ty <= t_next + 1e-15;
    const double u = qa.x() + du * t_next, v = qa.y() + dv * t_next;
    const bool implied = cross_x != cross_y && (cross_x ? OffLines(v) : OffLines(u));
    if (!implied && !PointFreeCells(u, v)) return false;
    if (cross_x) {
      next_x += sx;
      tx = (next_x - qa.x()) / du;
    }
    if (cross_y) {
      next_y += sy;
      ty = (next_y - qa.y()) / dv;
    }
    t_prev = t_next;
  }
  return true;
}

std::unique_ptr<CollisionChecker> MakeCollisionChecker(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    return std::make_unique<RectCollisionChecker>(*w);
  }
  return std::make_unique<GridCollisionChecker>(std::get<OccupancyGrid>(map));
}

}  // namespace dpnav
