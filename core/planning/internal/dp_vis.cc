#include "core/planning/internal/dp_vis.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "core/planning/internal/visibility_tangent.h"

namespace dpnav::planning_internal {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint32_t kPollEvery = 256;

struct Item {
  double f;
  double g;
  uint32_t node;
  uint32_t parent;
  bool unchecked;  // The segment parent -> node still needs its test.
  bool operator>(const Item& o) const { return f > o.f; }
};

// Per-thread scratch, reset by a stamp so a query costs what it touches.
struct Scratch {
  std::vector<double> best, h;
  std::vector<uint32_t> parent, seen, closed, h_seen;
  std::vector<Item> heap;
  uint32_t stamp = 0;

  void Reset(size_t n) {
    if (best.size() < n) {
      best.resize(n);
      h.resize(n);
      parent.resize(n);
      seen.resize(n, 0);
      closed.resize(n, 0);
      h_seen.resize(n, 0);
    }
    if (++stamp == 0) {
      std::fill(seen.begin(), seen.end(), 0);
      std::fill(closed.begin(), closed.end(), 0);
      std::fill(h_seen.begin(), h_seen.end(), 0);
      stamp = 1;
    }
    heap.clear();
  }
  bool Closed(uint32_t v) const { return closed[v] == stamp; }
  double Best(uint32_t v) const { return seen[v] == stamp ? best[v] : kInf; }
  void Push(const Item& it) {
    if (!it.unchecked) {
      best[it.node] = it.g;
      seen[it.node] = stamp;
    }
    heap.push_back(it);
    std::push_heap(heap.begin(), heap.end(), std::greater<Item>());
  }
  Item Pop() {
    std::pop_heap(heap.begin(), heap.end(), std::greater<Item>());
    const Item it = heap.back();
    heap.pop_back();
    return it;
  }
};

Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

// Obstacles that blocked an edge of the start (or of the goal): most of
// its other blocked edges pass through the same few, and a segment that
// enters a known obstacle's open interior needs no full test.
class Blockers {
 public:
  bool Rejects(const Vec2& a, const Vec2& b) const {
    for (int k = 0; k < count_; ++k) {
      if (SegmentEntersOpenBox(a, b, boxes_[k])) return true;
    }
    return false;
  }
  void Add(const Box& box) {
    if (count_ < kMax) {
      boxes_[count_++] = box;
      return;
    }
    boxes_[next_] = box;  // Full: replace round robin.
    next_ = (next_ + 1) % kMax;
  }

 private:
  static constexpr int kMax = 8;
  Box boxes_[kMax];
  int count_ = 0;
  int next_ = 0;
};

}  // namespace

bool BoundedVisibilitySearch(const VisibilityGraph& graph, const CollisionChecker& checker,
                             const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                             const StopCondition& stop, Polyline* out, VisSearchStats* stats) {
  const std::vector<Vec2>& nodes = graph.nodes();
  const uint32_t n = static_cast<uint32_t>(nodes.size());
  if (!(bound > 0)) return false;
  const std::vector<uint8_t>& quadrants = graph.quadrants();
  const std::vector<uint32_t>& edge_start = graph.edge_start();
  const std::vector<uint32_t>& edge_to = graph.edge_to();
  const std::vector<double>& edge_len = graph.edge_len();
  // Strict improvement only (guards against rounding ties with the bound).
  const double limit = bound * (1 - 1e-12);
  const Box ell = EllipseBounds(s, g, bound);
  // The straight segment first (it is no graph edge).
  if ((g - s).norm() < limit) {
    ++stats->collision_checks;
    if (checker.SegmentFree(s, g)) {
      *out = {s, g};
      return true;
    }
  }
  if (n == 0) return false;
  Scratch& sc = ThreadScratch();
  sc.Reset(n + 1);
  const uint32_t goal_id = n;
  auto h = [&](uint32_t v) {
    if (sc.h_seen[v] != sc.stamp) {
      sc.h[v] = (nodes[v] - g).norm();
      sc.h_seen[v] = sc.stamp;
    }
    return sc.h[v];
  };
  auto pos = [&](uint32_t v) -> const Vec2& { return v == goal_id ? g : nodes[v]; };

  // The start's edges: to every node in the ellipse, tangent at the node (a
  // node on the start itself needs neither tangency nor a test).
  for (uint32_t q = 0; q < n; ++q) {
    const Vec2& p = nodes[q];
    if (p.x() < ell.min.x() || p.x() > ell.max.x() || p.y() < ell.min.y() || p.y() > ell.max.y()) {
      continue;
    }
    const Vec2 d = s - p;
    const bool on_start = d.x() == 0 && d.y() == 0;
    if (!on_start && !Taut(quadrants[q], d)) continue;
    const double gq = on_start ? 0.0 : d.norm();
    const double f = gq + h(q);
    if (f >= limit) continue;
    sc.heap.push_back({f, gq, q, kNone, !on_start});
  }
  std::make_heap(sc.heap.begin(), sc.heap.end(), std::greater<Item>());

  Blockers at_start, at_goal;
  uint64_t checks = 0, rejects = 0, expanded = 0;
  uint32_t pops = 0;
  bool found = false;
  while (!sc.heap.empty()) {
    if (pops++ % kPollEvery == 0) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        stats->stopped = why;
        break;
      }
    }
    const Item it = sc.Pop();
    const uint32_t v = it.node;
    if (sc.Closed(v)) continue;
    if (it.unchecked) {
      const Vec2& from = it.parent == kNone ? s : nodes[it.parent];
      const Vec2& to = pos(v);
      Blockers& known = it.parent == kNone ? at_start : at_goal;
      if (known.Rejects(from, to)) {
        ++rejects;
        continue;
      }
      Box blocker;
      if (view != nullptr && view->is_grid() && view->SurelyBlocked(from, to, &blocker)) {
        ++rejects;
        known.Add(blocker);
        continue;
      }
      ++checks;
      bool found_blocker = false;
      const bool free = view != nullptr ? view->SegmentFree(from, to, &blocker, &found_blocker)
                                        : checker.SegmentFree(from, to);
      if (!free) {
        if (found_blocker) known.Add(blocker);
        continue;
      }
    }
    sc.closed[v] = sc.stamp;
    sc.parent[v] = it.parent;
    if (v == goal_id) {
      found = true;
      break;
    }
    ++expanded;
    const double gv = it.g;
    const Vec2 dg = g - nodes[v];
    if (dg.x() == 0 && dg.y() == 0) {
      sc.Push({gv, gv, goal_id, v, false});
    } else if (Taut(quadrants[v], dg)) {
      const double to_goal = gv + h(v);
      if (to_goal < limit) sc.Push({to_goal, to_goal, goal_id, v, true});
    }
    for (uint32_t e = edge_start[v]; e < edge_start[v + 1]; ++e) {
      const uint32_t w = edge_to[e];
      if (sc.Closed(w)) continue;
      const double gw = gv + edge_len[e];
      if (gw >= sc.Best(w)) continue;
      const double f = gw + h(w);
      if (f >= limit) continue;
      sc.Push({f, gw, w, v, false});
    }
  }
  stats->collision_checks += checks;
  stats->quick_rejects += rejects;
  stats->expansions += expanded;
  if (!found) return false;

  // Goal back to start; coincident points (start or goal on a node) collapse.
  Polyline rev{g};
  for (uint32_t v = sc.parent[goal_id]; v != kNone; v = sc.parent[v]) {
    if (nodes[v] != rev.back()) rev.push_back(nodes[v]);
  }
  if (s != rev.back()) rev.push_back(s);
  out->assign(rev.rbegin(), rev.rend());
  return true;
}

}  // namespace dpnav::planning_internal
