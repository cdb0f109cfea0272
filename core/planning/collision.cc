#include "core/planning/collision.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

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

RectCollisionChecker::RectCollisionChecker(const RectWorld& world)
    : CollisionChecker(Box{Vec2(0, 0), Vec2(world.width, world.height)}) {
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
  std::vector<std::vector<uint32_t>> buckets(static_cast<size_t>(nx_) * ny_);
  for (uint32_t k = 0; k < obstacles_.size(); ++k) {
    const Box& b = obstacles_[k];
    // Clamped as doubles before the cast: an obstacle grown by a huge robot
    // radius reaches far outside the world, past int (found by fuzzing).
    const auto bucket = [](double v, double step, int n) {
      return static_cast<int>(std::clamp(std::floor(v / step), 0.0, n - 1.0));
    };
    int i0 = bucket(b.min.x(), bucket_w_, nx_);
    int i1 = bucket(b.max.x(), bucket_w_, nx_);
    int j0 = bucket(b.min.y(), bucket_h_, ny_);
    int j1 = bucket(b.max.y(), bucket_h_, ny_);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) buckets[static_cast<size_t>(j) * nx_ + i].push_back(k);
  }
  bucket_start_.reserve(buckets.size() + 1);
  bucket_start_.push_back(0);
  for (const auto& bk : buckets) {
    bucket_items_.insert(bucket_items_.end(), bk.begin(), bk.end());
    bucket_start_.push_back(static_cast<uint32_t>(bucket_items_.size()));
  }
}

size_t RectCollisionChecker::BytesHeld() const {
  return obstacles_.capacity() * sizeof(Box) + bucket_start_.capacity() * 4 +
         bucket_items_.capacity() * 4;
}

bool RectCollisionChecker::PointFree(const Vec2& p) const {
  if (!Inside(p)) return false;
  int i = std::clamp(static_cast<int>(std::floor(p.x() / bucket_w_)), 0, nx_ - 1);
  int j = std::clamp(static_cast<int>(std::floor(p.y() / bucket_h_)), 0, ny_ - 1);
  size_t b = static_cast<size_t>(j) * nx_ + i;
  for (uint32_t k = bucket_start_[b]; k < bucket_start_[b + 1]; ++k) {
    if (obstacles_[bucket_items_[k]].ContainsOpen(p)) return false;
  }
  return true;
}

bool RectCollisionChecker::SegmentFree(const Vec2& a, const Vec2& b) const {
  if (!Inside(a) || !Inside(b)) return false;
  if (a == b) return PointFree(a);
  // Walk the buckets along the segment. Any part of positive length inside an
  // obstacle lies, in part, within one bucket interval, and the obstacle is
  // listed in every bucket its closed box meets.
  const double ua = a.x() / bucket_w_, va = a.y() / bucket_h_;
  const double ub = b.x() / bucket_w_, vb = b.y() / bucket_h_;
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
    for (uint32_t k = bucket_start_[bk]; k < bucket_start_[bk + 1]; ++k) {
      if (SegmentEntersOpenBox(a, b, obstacles_[bucket_items_[k]])) return false;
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
