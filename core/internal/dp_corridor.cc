#include "core/internal/dp_corridor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

namespace dpnav::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

bool CorridorSearch(const std::vector<Corner>& corners, const CollisionChecker& checker,
                    const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                    uint64_t max_checks, Polyline* out, CorridorStats* stats) {
  // Node 0 is s, node 1 is g (no quadrant), then the corners. The queue holds
  // edges (v -> w) not yet tested, cheapest f = g(v) + |vw| + h(w) first; an
  // edge is tested only when it is popped and w is still open, so blocked
  // edges that never matter are never tested (lazy A* over the edges).
  const int n = static_cast<int>(corners.size()) + 2;
  std::vector<double> x(n), y(n), h(n), dist(n, kInf);
  std::vector<int8_t> qx(n, 0), qy(n, 0);
  std::vector<int> parent(n, -1);
  std::vector<uint8_t> closed(n, 0);
  x[0] = s.x(), y[0] = s.y(), x[1] = g.x(), y[1] = g.y();
  for (int i = 2; i < n; ++i) {
    const Corner& c = corners[static_cast<size_t>(i - 2)];
    x[i] = c.p.x(), y[i] = c.p.y(), qx[i] = c.sx, qy[i] = c.sy;
  }
  for (int i = 0; i < n; ++i) h[i] = std::hypot(x[i] - g.x(), y[i] - g.y());

  // Buckets of about 6 nodes, so an expansion skips the buckets that cannot
  // lie on a path shorter than the bound.
  double x0 = x[0], x1 = x[0], y0 = y[0], y1 = y[0];
  for (int i = 1; i < n; ++i) {
    x0 = std::min(x0, x[i]), x1 = std::max(x1, x[i]);
    y0 = std::min(y0, y[i]), y1 = std::max(y1, y[i]);
  }
  const int side = std::clamp(static_cast<int>(std::sqrt(n / 6.0)), 1, 64);
  const double bw = std::max((x1 - x0) / side, 1e-12), bh = std::max((y1 - y0) / side, 1e-12);
  std::vector<int> bucket_start(static_cast<size_t>(side * side) + 1, 0), items(n);
  auto bucket_of = [&](int i) {
    const int bx = std::min(side - 1, static_cast<int>((x[i] - x0) / bw));
    const int by = std::min(side - 1, static_cast<int>((y[i] - y0) / bh));
    return by * side + bx;
  };
  for (int i = 1; i < n; ++i) ++bucket_start[static_cast<size_t>(bucket_of(i)) + 1];
  for (size_t b = 1; b < bucket_start.size(); ++b) bucket_start[b] += bucket_start[b - 1];
  {
    std::vector<int> fill(bucket_start.begin(), bucket_start.end() - 1);
    for (int i = 1; i < n; ++i)
      items[static_cast<size_t>(fill[static_cast<size_t>(bucket_of(i))]++)] = i;
  }
  auto rect_dist = [&](int bx, int by, double px, double py) {
    const double rx0 = x0 + bx * bw, ry0 = y0 + by * bh;
    const double dx = std::max({rx0 - px, 0.0, px - (rx0 + bw)});
    const double dy = std::max({ry0 - py, 0.0, py - (ry0 + bh)});
    return std::sqrt(dx * dx + dy * dy);
  };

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
  std::vector<Edge> heap;
  const std::greater<Edge> later;
  uint64_t checks = 0;
  auto expand = [&](int v) {
    closed[v] = 1;
    ++stats->expansions;
    const double dv = dist[v], vx = x[v], vy = y[v];
    const double room = limit - dv;
    // The turn at v: incoming direction (v - parent), v's quadrant.
    const bool corner = v >= 2;
    const double ix = corner ? vx - x[parent[v]] : 0, iy = corner ? vy - y[parent[v]] : 0;
    const int sx = qx[v], sy = qy[v];
    const double side_in = ix * sy - iy * sx;
    for (int by = 0; by < side; ++by) {
      for (int bx = 0; bx < side; ++bx) {
        if (rect_dist(bx, by, vx, vy) + rect_dist(bx, by, g.x(), g.y()) >= room) continue;
        const size_t b = static_cast<size_t>(by * side + bx);
        for (int k = bucket_start[b]; k < bucket_start[b + 1]; ++k) {
          const int w = items[static_cast<size_t>(k)];
          if (closed[w]) continue;
          ++stats->relaxations;
          const double ox = x[w] - vx, oy = y[w] - vy;
          // Tangent at w (a bend there must not enter w's obstacle).
          if (w >= 2 && (ox * qx[w]) * (oy * qy[w]) > 0) continue;
          if (corner) {
            // Tangent when leaving v, and turning around v's obstacle.
            if ((ox * sx) * (oy * sy) > 0) continue;
            const double turn = ix * oy - iy * ox;
            if (!((turn > 0 && side_in > 0) || (turn < 0 && side_in < 0))) continue;
          }
          const double d = dv + std::sqrt(ox * ox + oy * oy);
          if (d + h[w] >= limit) continue;
          heap.push_back({d + h[w], d, v, w});
          std::push_heap(heap.begin(), heap.end(), later);
          ++stats->pushes;
        }
      }
    }
  };
  dist[0] = 0;
  expand(0);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const Edge e = heap.back();
    heap.pop_back();
    if (closed[e.to]) continue;
    const Vec2 a(x[e.from], y[e.from]), b(x[e.to], y[e.to]);
    if (view != nullptr && view->SurelyBlocked(a, b)) {
      ++stats->quick_rejects;
      continue;
    }
    if (++checks > max_checks) break;
    if (!checker.SegmentFree(a, b)) {
      ++stats->failed;
      continue;
    }
    dist[e.to] = e.d;
    parent[e.to] = e.from;
    if (e.to == 1) {
      closed[1] = 1;
      break;
    }
    expand(e.to);
  }
  stats->collision_checks += checks;
  if (!closed[1]) return false;
  out->clear();
  for (int v = 1; v >= 0; v = parent[v]) out->push_back(Vec2(x[v], y[v]));
  std::reverse(out->begin(), out->end());
  return true;
}

}  // namespace dpnav::internal
