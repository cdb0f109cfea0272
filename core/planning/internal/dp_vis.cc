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

// A heap entry, 16 bytes: the heap's sift moves half of what a full record
// would. A tested ("checked") entry carries no g or parent: every push of a
// node strictly lowers its best g and writes it, with its parent, to the
// node's state, and entries of one node pop in the order of their g (same
// h), so the first one popped finds its own g and parent there. Untested
// entries (the start's and the goal's edges, several per node) keep their
// parent here; their g is recomputed from f or from the start.
struct Item {
  double f;
  uint32_t node;
  uint32_t from;  // kChecked, or the untested edge's tail (kFromStart: s).
  bool operator>(const Item& o) const { return f > o.f; }
};
constexpr uint32_t kChecked = kNone;
constexpr uint32_t kFromStart = kNone - 1;

// Per node, everything the inner loop reads, in one record (one cache line
// holds two): stamps say which fields belong to this query.
struct NodeState {
  double best;  // Lowest g pushed (valid when seen == stamp).
  double h;     // |node - g| (valid when h_seen == stamp).
  uint32_t seen, closed, h_seen;
  uint32_t parent;  // Of the best push; of the popped edge once closed.
};

// Per-thread scratch, reset by a stamp so a query costs what it touches.
struct Scratch {
  std::vector<NodeState> node;
  std::vector<Item> heap;
  uint32_t stamp = 0;

  void Reset(size_t n) {
    if (node.size() < n) node.resize(n, NodeState{0, 0, 0, 0, 0, kNone});
    if (++stamp == 0) {
      for (NodeState& st : node) st.seen = st.closed = st.h_seen = 0;
      stamp = 1;
    }
    heap.clear();
  }
  bool Closed(uint32_t v) const { return node[v].closed == stamp; }
  double Best(uint32_t v) const { return node[v].seen == stamp ? node[v].best : kInf; }
  // A tested edge parent -> v of length g (f = g + h(v)).
  void PushChecked(uint32_t v, double f, double g, uint32_t parent) {
    AppendChecked(v, f, g, parent);
    std::push_heap(heap.begin(), heap.end(), std::greater<Item>());
  }
  void AppendChecked(uint32_t v, double f, double g, uint32_t parent) {
    NodeState& st = node[v];
    st.best = g;
    st.seen = stamp;
    st.parent = parent;
    heap.push_back({f, v, kChecked});
  }
  void PushUnchecked(uint32_t v, double f, uint32_t from) {
    heap.push_back({f, v, from});
    std::push_heap(heap.begin(), heap.end(), std::greater<Item>());
  }
  // Many entries at once (the start's edges): one O(n) heapify.
  void AppendUnchecked(uint32_t v, double f, uint32_t from) { heap.push_back({f, v, from}); }
  void Heapify() { std::make_heap(heap.begin(), heap.end(), std::greater<Item>()); }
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
    const double x0 = std::min(a.x(), b.x()), x1 = std::max(a.x(), b.x());
    const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
    for (int k = 0; k < count_; ++k) {
      const Box& box = boxes_[k];
      // A segment inside a closed half-plane of one of the box's sides
      // misses its open interior: the cheap comparisons first (most of the
      // start's edges point away from its few blockers).
      if (x1 <= box.min.x() || x0 >= box.max.x() || y1 <= box.min.y() || y0 >= box.max.y()) {
        continue;
      }
      if (SegmentEntersOpenBox(a, b, box)) return true;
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

// One bounded A* (the state of one call).
class BoundedSearch {
 public:
  BoundedSearch(const VisibilityGraph& graph, const CollisionChecker& checker,
                const ObstacleView* view, const Vec2& s, const Vec2& g, double limit)
      : nodes_(graph.nodes()),
        quadrants_(graph.quadrants()),
        edge_start_(graph.edge_start()),
        edge_to_(graph.edge_to()),
        edge_len_(graph.edge_len()),
        checker_(checker),
        view_(view),
        s_(s),
        g_(g),
        limit_(limit),
        goal_id_(static_cast<uint32_t>(nodes_.size())),
        sc_(ThreadScratch()) {
    sc_.Reset(nodes_.size() + 1);
  }

  // The start's edges: to every node in the ellipse, tangent at the node (a
  // node on the start itself needs neither tangency nor a test).
  void PushStartEdges(const Box& ell) {
    const uint32_t n = goal_id_;
    for (uint32_t q = 0; q < n; ++q) {
      const Vec2& p = nodes_[q];
      if (p.x() < ell.min.x() || p.x() > ell.max.x() || p.y() < ell.min.y() ||
          p.y() > ell.max.y()) {
        continue;
      }
      const Vec2 d = s_ - p;
      if (d.x() == 0 && d.y() == 0) {
        const double f = H(q);
        if (f < limit_) sc_.AppendChecked(q, f, 0.0, kNone);
        continue;
      }
      if (!Taut(quadrants_[q], d)) continue;
      const double f = StartG(q) + H(q);
      if (f < limit_) sc_.AppendUnchecked(q, f, kFromStart);
    }
    sc_.Heapify();
  }

  // A* until the goal is closed (true), the heap runs dry or `stop` fires.
  bool Run(const StopCondition& stop, VisSearchStats* stats) {
    uint32_t pops = 0;
    bool found = false;
    while (!sc_.heap.empty()) {
      if (pops++ % kPollEvery == 0) {
        if (StopReason why = stop.Check(); why != StopReason::kNone) {
          stats->stopped = why;
          break;
        }
      }
      const Item it = sc_.Pop();
      const uint32_t v = it.node;
      if (sc_.Closed(v)) continue;
      double gv;
      if (it.from == kChecked) {
        gv = sc_.node[v].best;
      } else {
        if (!EdgeFree(it.from, v)) continue;
        sc_.node[v].parent = it.from == kFromStart ? kNone : it.from;
        gv = it.from == kFromStart ? StartG(v) : it.f;
      }
      sc_.node[v].closed = sc_.stamp;
      if (v == goal_id_) {
        found = true;
        break;
      }
      ++expanded_;
      Expand(v, gv);
    }
    stats->collision_checks += checks_;
    stats->quick_rejects += rejects_;
    stats->expansions += expanded_;
    return found;
  }

  // Goal back to start; coincident points (start or goal on a node) collapse.
  void TracePath(Polyline* out) const {
    Polyline rev{g_};
    for (uint32_t v = sc_.node[goal_id_].parent; v != kNone; v = sc_.node[v].parent) {
      if (nodes_[v] != rev.back()) rev.push_back(nodes_[v]);
    }
    if (s_ != rev.back()) rev.push_back(s_);
    out->assign(rev.rbegin(), rev.rend());
  }

 private:
  double H(uint32_t v) {
    NodeState& st = sc_.node[v];
    if (st.h_seen != sc_.stamp) {
      st.h = (nodes_[v] - g_).norm();
      st.h_seen = sc_.stamp;
    }
    return st.h;
  }
  // The same expression for the start edge's f and its g after the pop.
  double StartG(uint32_t q) const { return (s_ - nodes_[q]).norm(); }

  // The lazy test of a start or goal edge.
  bool EdgeFree(uint32_t from_id, uint32_t v) {
    const bool from_start = from_id == kFromStart;
    const Vec2& from = from_start ? s_ : nodes_[from_id];
    const Vec2& to = v == goal_id_ ? g_ : nodes_[v];
    Blockers& known = from_start ? at_start_ : at_goal_;
    if (known.Rejects(from, to)) {
      ++rejects_;
      return false;
    }
    Box blocker;
    if (view_ != nullptr && view_->is_grid() && view_->SurelyBlocked(from, to, &blocker)) {
      ++rejects_;
      known.Add(blocker);
      return false;
    }
    ++checks_;
    bool found_blocker = false;
    const bool free = view_ != nullptr ? view_->SegmentFree(from, to, &blocker, &found_blocker)
                                       : checker_.SegmentFree(from, to);
    if (!free && found_blocker) known.Add(blocker);
    return free;
  }

  // The goal edge of v (tested when popped) and v's graph edges.
  void Expand(uint32_t v, double gv) {
    const Vec2 dg = g_ - nodes_[v];
    if (dg.x() == 0 && dg.y() == 0) {
      if (gv < sc_.Best(goal_id_)) sc_.PushChecked(goal_id_, gv, gv, v);
    } else if (Taut(quadrants_[v], dg)) {
      const double to_goal = gv + H(v);
      if (to_goal < limit_) sc_.PushUnchecked(goal_id_, to_goal, v);
    }
    for (uint32_t e = edge_start_[v]; e < edge_start_[v + 1]; ++e) {
      const uint32_t w = edge_to_[e];
      if (sc_.Closed(w)) continue;
      const double gw = gv + edge_len_[e];
      if (gw >= sc_.Best(w)) continue;
      const double f = gw + H(w);
      if (f >= limit_) continue;
      sc_.PushChecked(w, f, gw, v);
    }
  }

  const std::vector<Vec2>& nodes_;
  const std::vector<uint8_t>& quadrants_;
  const std::vector<uint32_t>& edge_start_;
  const std::vector<uint32_t>& edge_to_;
  const std::vector<double>& edge_len_;
  const CollisionChecker& checker_;
  const ObstacleView* view_;
  const Vec2 s_, g_;
  const double limit_;
  const uint32_t goal_id_;
  Scratch& sc_;
  Blockers at_start_, at_goal_;
  uint64_t checks_ = 0, rejects_ = 0, expanded_ = 0;
};

}  // namespace

bool BoundedVisibilitySearch(const VisibilityGraph& graph, const CollisionChecker& checker,
                             const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                             const StopCondition& stop, Polyline* out, VisSearchStats* stats) {
  if (!(bound > 0)) return false;
  // Strict improvement only (guards against rounding ties with the bound).
  const double limit = bound * (1 - 1e-12);
  // The straight segment first (it is no graph edge).
  if ((g - s).norm() < limit) {
    ++stats->collision_checks;
    if (checker.SegmentFree(s, g)) {
      *out = {s, g};
      return true;
    }
  }
  if (graph.nodes().empty()) return false;
  BoundedSearch search(graph, checker, view, s, g, limit);
  search.PushStartEdges(EllipseBounds(s, g, bound));
  if (!search.Run(stop, stats)) return false;
  search.TracePath(out);
  return true;
}

}  // namespace dpnav::planning_internal
