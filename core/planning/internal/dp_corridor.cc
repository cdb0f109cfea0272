#include "core/planning/internal/dp_corridor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

namespace dpnav::planning_internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Could some offset d in [x0, x1] x [y0, y1] leave a corner with quadrant
// (sx, sy) along a taut turn (tangent there, turning to the side of the
// incoming direction (ix, iy) where side_in says the obstacle is)? The
// allowed offsets form the two quadrants where d.x * sx and d.y * sy have
// opposite signs (or a zero), cut by the half-plane of the turn; the test is
// conservative (true when unsure).
bool ConeMeetsRect(double x0, double y0, double x1, double y1, double sx, double sy, double ix,
                   double iy, double side_in) {
  for (int q = 0; q < 2; ++q) {
    // q = 0: d.x * sx >= 0 >= d.y * sy; q = 1: d.x * sx <= 0 <= d.y * sy.
    const double ux = q == 0 ? sx : -sx, uy = q == 0 ? -sy : sy;
    // The part of the rectangle where d.x * ux >= 0 and d.y * uy >= 0.
    double ax0 = x0, ax1 = x1, ay0 = y0, ay1 = y1;
    if (ux > 0)
      ax0 = std::max(ax0, 0.0);
    else
      ax1 = std::min(ax1, 0.0);
    if (uy > 0)
      ay0 = std::max(ay0, 0.0);
    else
      ay1 = std::min(ay1, 0.0);
    if (ax0 > ax1 || ay0 > ay1) continue;
    // Some corner of that part strictly on the turn's side.
    for (double cx : {ax0, ax1}) {
      for (double cy : {ay0, ay1}) {
        const double turn = ix * cy - iy * cx;
        if ((side_in > 0 && turn > 0) || (side_in < 0 && turn < 0)) return true;
      }
    }
  }
  return false;
}

}  // namespace

bool CorridorSearch(const std::vector<Corner>& corners, const CollisionChecker& checker,
                    const ObstacleView* view, const Vec2& s, const Vec2& g,
                    const CorridorLimits& limits, const StopCondition& stop, Polyline* out,
                    CorridorStats* stats) {
  const double bound = limits.bound;
  const uint64_t max_checks = limits.max_checks;
  const uint64_t max_relaxations = limits.max_relaxations;
  const double weight = limits.weight;
  const double max_edge = limits.max_edge;
  // Nodes are s, g and the corners. The queue holds edges (v -> w) not yet
  // tested, cheapest f = g(v) + |vw| + h(w) first; an edge is tested only
  // when it is popped and w is still open, so blocked edges that never
  // matter are never tested (lazy A* over the edges).
  const int n = static_cast<int>(corners.size()) + 2;
  std::vector<Vec2> pos(static_cast<size_t>(n));
  std::vector<int8_t> qx0(static_cast<size_t>(n), 0), qy0(static_cast<size_t>(n), 0);
  pos[0] = s;
  pos[1] = g;
  for (int i = 2; i < n; ++i) {
    const Corner& c = corners[static_cast<size_t>(i - 2)];
    pos[static_cast<size_t>(i)] = c.p;
    qx0[static_cast<size_t>(i)] = c.sx;
    qy0[static_cast<size_t>(i)] = c.sy;
  }

  // Buckets of about 6 nodes, so an expansion skips the buckets that cannot
  // lie on a path shorter than the bound. Nodes are renumbered in bucket
  // order, so each bucket is a contiguous index range.
  double x0 = s.x(), x1 = s.x(), y0 = s.y(), y1 = s.y();
  for (const Vec2& p : pos) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  }
  const int side = std::clamp(static_cast<int>(std::sqrt(n / 12.0)), 1, 64);
  const int nb = side * side;
  const double bw = std::max((x1 - x0) / side, 1e-12), bh = std::max((y1 - y0) / side, 1e-12);
  std::vector<int> bucket_of(static_cast<size_t>(n)), start(static_cast<size_t>(nb) + 1, 0);
  for (int i = 0; i < n; ++i) {
    const Vec2& p = pos[static_cast<size_t>(i)];
    const int bx = std::min(side - 1, static_cast<int>((p.x() - x0) / bw));
    const int by = std::min(side - 1, static_cast<int>((p.y() - y0) / bh));
    bucket_of[static_cast<size_t>(i)] = by * side + bx;
    ++start[static_cast<size_t>(by * side + bx) + 1];
  }
  for (int b = 0; b < nb; ++b) start[static_cast<size_t>(b) + 1] += start[static_cast<size_t>(b)];
  std::vector<int> slot(static_cast<size_t>(n));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i)
      slot[static_cast<size_t>(i)] = fill[static_cast<size_t>(bucket_of[static_cast<size_t>(i)])]++;
  }
  std::vector<double> X(static_cast<size_t>(n)), Y(static_cast<size_t>(n)),
      H(static_cast<size_t>(n));
  std::vector<double> QX(static_cast<size_t>(n)), QY(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(slot[static_cast<size_t>(i)]);
    X[k] = pos[static_cast<size_t>(i)].x();
    Y[k] = pos[static_cast<size_t>(i)].y();
    QX[k] = qx0[static_cast<size_t>(i)];
    QY[k] = qy0[static_cast<size_t>(i)];
    H[k] = (pos[static_cast<size_t>(i)] - g).norm();
  }
  const int src = slot[0], dst = slot[1];
  // Lower bound of |q - g| over each bucket.
  std::vector<double> bucket_to_goal(static_cast<size_t>(nb));
  for (int b = 0; b < nb; ++b) {
    const double rx0 = x0 + (b % side) * bw, ry0 = y0 + (b / side) * bh;
    const double dx = std::max({rx0 - g.x(), 0.0, g.x() - (rx0 + bw)});
    const double dy = std::max({ry0 - g.y(), 0.0, g.y() - (ry0 + bh)});
    bucket_to_goal[static_cast<size_t>(b)] = std::sqrt(dx * dx + dy * dy);
  }

  std::vector<double> dist(static_cast<size_t>(n), kInf);
  std::vector<int> parent(static_cast<size_t>(n), -1);
  std::vector<uint8_t> closed(static_cast<size_t>(n), 0);
  // Strict improvement only (guards against rounding ties with the bound).
  const double limit = bound * (1 - 1e-12);
  struct Edge {
    double f;
    double d;
    int from, to;
    bool operator>(const Edge& o) const {
      return f > o.f || (f == o.f && (to > o.to || (to == o.to && from > o.from)));
    }
  };
  // Obstacle boxes (rect worlds: a box; grids: a straight run of blocked
  // cells) that blocked an edge at each node: tried first on the node's
  // later edges, which they often block too. A segment entering such a box's
  // open interior is certainly not free.
  const bool rect = view != nullptr && view->is_rect();
  const bool grid = view != nullptr && view->is_grid();
  constexpr int kBlockers = 4;
  std::vector<Box> blockers(view != nullptr ? static_cast<size_t>(n) * kBlockers : 0);
  std::vector<uint8_t> num_blockers(view != nullptr ? static_cast<size_t>(n) : 0, 0);
  auto blocked_by_known = [&](int v, int w, const Vec2& a, const Vec2& b) {
    for (int node : {v, w}) {
      const Box* list = blockers.data() + static_cast<size_t>(node) * kBlockers;
      for (int k = 0; k < num_blockers[static_cast<size_t>(node)]; ++k) {
        if (SegmentEntersOpenBox(a, b, list[k])) return true;
      }
    }
    return false;
  };
  auto remember = [&](int node, const Box& box) {
    Box* list = blockers.data() + static_cast<size_t>(node) * kBlockers;
    uint8_t& count = num_blockers[static_cast<size_t>(node)];
    if (count < kBlockers) {
      list[count++] = box;
      return;
    }
    // Full: the newest replaces the oldest.
    std::move(list + 1, list + kBlockers, list);
    list[kBlockers - 1] = box;
  };
  std::vector<Edge> heap;
  const std::greater<Edge> later;
  uint64_t checks = 0, relaxations = 0, pushes = 0, expansions = 0;
  const double* xs = X.data();
  const double* ys = Y.data();
  const double* hs = H.data();
  const double* qxs = QX.data();
  const double* qys = QY.data();
  const uint8_t* done = closed.data();

  const double max_edge2 = max_edge * max_edge;
  auto expand = [&](int v) {
    closed[static_cast<size_t>(v)] = 1;
    ++expansions;
    const double dv = dist[static_cast<size_t>(v)], vx = xs[v], vy = ys[v];
    const double room = limit - dv;
    // The turn at v: incoming direction (v - parent) and v's quadrant; s and
    // g have no quadrant (any turn).
    const bool corner = qxs[v] != 0;
    const int pv = parent[static_cast<size_t>(v)];
    const double ix = corner ? vx - xs[pv] : 0, iy = corner ? vy - ys[pv] : 0;
    const double sx = qxs[v], sy = qys[v];
    const double side_in = ix * sy - iy * sx;
    for (int by = 0; by < side; ++by) {
      const double ry0 = y0 + by * bh;
      const double gy = std::max({ry0 - vy, 0.0, vy - (ry0 + bh)});
      if (gy >= room || gy > max_edge) continue;
      for (int bx = 0; bx < side; ++bx) {
        const int b = by * side + bx;
        const int k0 = start[static_cast<size_t>(b)], k1 = start[static_cast<size_t>(b) + 1];
        if (k0 == k1) continue;
        const double rx0 = x0 + bx * bw;
        const double gx = std::max({rx0 - vx, 0.0, vx - (rx0 + bw)});
        if (std::max(gx, gy) + bucket_to_goal[static_cast<size_t>(b)] >= room) continue;
        if (gx > max_edge) continue;
        if (corner && !ConeMeetsRect(rx0 - vx, ry0 - vy, rx0 + bw - vx, ry0 + bh - vy, sx, sy, ix,
                                     iy, side_in)) {
          continue;
        }
        for (int w = k0; w < k1; ++w) {
          if (done[w]) continue;
          ++relaxations;
          const double ox = xs[w] - vx, oy = ys[w] - vy;
          // Tangent at w: the segment must not point into w's obstacle.
          if ((ox * qxs[w]) * (oy * qys[w]) > 0) continue;
          if (corner) {
            // Tangent when leaving v, and turning around v's obstacle.
            if ((ox * sx) * (oy * sy) > 0) continue;
            const double turn = ix * oy - iy * ox;
            if (!((turn > 0 && side_in > 0) || (turn < 0 && side_in < 0))) continue;
          }
          const double len2 = ox * ox + oy * oy;
          // Long edges only to the goal (the taut pull straightens chains).
          if (len2 > max_edge2 && w != dst) continue;
          const double d = dv + std::sqrt(len2);
          const double f = d + hs[w];
          if (f >= limit) continue;
          heap.push_back({d + weight * hs[w], d, v, w});
          std::push_heap(heap.begin(), heap.end(), later);
          ++pushes;
        }
      }
    }
    return relaxations <= max_relaxations;
  };
  dist[static_cast<size_t>(src)] = 0;
  bool within_budget = expand(src);
  uint64_t pops = 0;
  while (within_budget && !heap.empty()) {
    if (++pops % 256 == 0) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        stats->stopped = why;
        break;
      }
    }
    std::pop_heap(heap.begin(), heap.end(), later);
    const Edge e = heap.back();
    heap.pop_back();
    if (closed[static_cast<size_t>(e.to)]) continue;
    const Vec2 a(xs[e.from], ys[e.from]), b(xs[e.to], ys[e.to]);
    Box blocker;
    if (view != nullptr && blocked_by_known(e.from, e.to, a, b)) {
      ++stats->quick_rejects;
      continue;
    }
    if (grid && view->SurelyBlocked(a, b, &blocker)) {
      ++stats->quick_rejects;
      remember(e.from, blocker);
      remember(e.to, blocker);
      continue;
    }
    if (++checks > max_checks) break;
    // Grids: the view's faster copy of the checker's test.
    bool found_blocker = false;
    const bool free = grid   ? view->SegmentFree(a, b, &blocker, &found_blocker)
                      : rect ? view->SegmentFree(a, b, &blocker, &found_blocker)
                             : checker.SegmentFree(a, b);
    if (!free) {
      ++stats->failed;
      if (found_blocker) {
        remember(e.from, blocker);
        remember(e.to, blocker);
      }
      continue;
    }
    dist[static_cast<size_t>(e.to)] = e.d;
    parent[static_cast<size_t>(e.to)] = e.from;
    if (e.to == dst) {
      closed[static_cast<size_t>(dst)] = 1;
      break;
    }
    within_budget = expand(e.to);
  }
  stats->collision_checks += checks;
  stats->relaxations += relaxations;
  stats->pushes += pushes;
  stats->expansions += expansions;
  if (!closed[static_cast<size_t>(dst)]) return false;
  out->clear();
  for (int v = dst; v >= 0; v = parent[static_cast<size_t>(v)]) out->push_back(Vec2(xs[v], ys[v]));
  std::reverse(out->begin(), out->end());
  return true;
}

}  // namespace dpnav::planning_internal
