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

// The search's nodes (s, g and the corners) in buckets of about 6, so an
// expansion skips the buckets that cannot lie on a path shorter than the
// bound. Nodes are renumbered in bucket order, so each bucket is a contiguous
// index range; s is node `src`, g node `dst`.
struct BucketedNodes {
  int n = 0;
  int side = 1;  // side x side buckets over the nodes' bounding box.
  double x0 = 0, y0 = 0, bw = 1, bh = 1;
  std::vector<int> start;               // Bucket b holds [start[b], start[b + 1]).
  std::vector<double> x, y, h, qx, qy;  // Position, |p - g|, quadrant.
  std::vector<double> bucket_to_goal;   // Lower bound of |q - g| per bucket.
  int src = 0, dst = 0;
};

BucketedNodes BucketNodes(const std::vector<Corner>& corners, const Vec2& s, const Vec2& g) {
  BucketedNodes nodes;
  const int n = static_cast<int>(corners.size()) + 2;
  nodes.n = n;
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
  double x0 = s.x(), x1 = s.x(), y0 = s.y(), y1 = s.y();
  for (const Vec2& p : pos) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  }
  const int side = std::clamp(static_cast<int>(std::sqrt(n / 12.0)), 1, 64);
  const int nb = side * side;
  const double bw = std::max((x1 - x0) / side, 1e-12), bh = std::max((y1 - y0) / side, 1e-12);
  nodes.side = side;
  nodes.x0 = x0, nodes.y0 = y0, nodes.bw = bw, nodes.bh = bh;
  std::vector<int> bucket_of(static_cast<size_t>(n));
  std::vector<int>& start = nodes.start;
  start.assign(static_cast<size_t>(nb) + 1, 0);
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
  for (std::vector<double>* v : {&nodes.x, &nodes.y, &nodes.h, &nodes.qx, &nodes.qy}) {
    v->resize(static_cast<size_t>(n));
  }
  for (int i = 0; i < n; ++i) {
    const size_t k = static_cast<size_t>(slot[static_cast<size_t>(i)]);
    nodes.x[k] = pos[static_cast<size_t>(i)].x();
    nodes.y[k] = pos[static_cast<size_t>(i)].y();
    nodes.qx[k] = qx0[static_cast<size_t>(i)];
    nodes.qy[k] = qy0[static_cast<size_t>(i)];
    nodes.h[k] = (pos[static_cast<size_t>(i)] - g).norm();
  }
  nodes.src = slot[0];
  nodes.dst = slot[1];
  nodes.bucket_to_goal.resize(static_cast<size_t>(nb));
  for (int b = 0; b < nb; ++b) {
    const double rx0 = x0 + (b % side) * bw, ry0 = y0 + (b / side) * bh;
    const double dx = std::max({rx0 - g.x(), 0.0, g.x() - (rx0 + bw)});
    const double dy = std::max({ry0 - g.y(), 0.0, g.y() - (ry0 + bh)});
    nodes.bucket_to_goal[static_cast<size_t>(b)] = std::sqrt(dx * dx + dy * dy);
  }
  return nodes;
}

// Obstacle boxes (rect worlds: a box; grids: a straight run of blocked
// cells) that blocked an edge at each node: tried first on the node's later
// edges, which they often block too. A segment entering such a box's open
// interior is certainly not free.
class KnownBlockers {
 public:
  explicit KnownBlockers(int nodes)
      : boxes_(static_cast<size_t>(nodes) * kPerNode), count_(static_cast<size_t>(nodes), 0) {}

  bool Block(int v, int w, const Vec2& a, const Vec2& b) const {
    for (int node : {v, w}) {
      const Box* list = boxes_.data() + static_cast<size_t>(node) * kPerNode;
      for (int k = 0; k < count_[static_cast<size_t>(node)]; ++k) {
        if (SegmentEntersOpenBox(a, b, list[k])) return true;
      }
    }
    return false;
  }

  void Remember(int node, const Box& box) {
    Box* list = boxes_.data() + static_cast<size_t>(node) * kPerNode;
    uint8_t& count = count_[static_cast<size_t>(node)];
    if (count < kPerNode) {
      list[count++] = box;
      return;
    }
    // Full: the newest replaces the oldest.
    std::move(list + 1, list + kPerNode, list);
    list[kPerNode - 1] = box;
  }

 private:
  static constexpr int kPerNode = 4;
  std::vector<Box> boxes_;
  std::vector<uint8_t> count_;
};

// An edge (from -> to) not yet tested; d = g(from) + |from to|, f its key.
struct Edge {
  double f;
  double d;
  int from, to;
  bool operator>(const Edge& o) const {
    return f > o.f || (f == o.f && (to > o.to || (to == o.to && from > o.from)));
  }
};

// The lazy A* over the bucketed nodes: the queue holds edges (v -> w) not
// yet tested, cheapest f = g(v) + |vw| + h(w) first; an edge is tested only
// when it is popped and w is still open, so blocked edges that never matter
// are never tested.
class LazyCornerAstar {
 public:
  LazyCornerAstar(const BucketedNodes& nodes, const CorridorLimits& limits)
      : nodes_(nodes),
        limits_(limits),
        // Strict improvement only (guards against rounding ties with the bound).
        limit_(limits.bound * (1 - 1e-12)),
        max_edge2_(limits.max_edge * limits.max_edge),
        dist_(static_cast<size_t>(nodes.n), kInf),
        parent_(static_cast<size_t>(nodes.n), -1),
        closed_(static_cast<size_t>(nodes.n), 0) {
    dist_[static_cast<size_t>(nodes.src)] = 0;
  }

  // Closes v and queues its edges to open nodes that a taut turn at v may
  // take and that can lie on a path shorter than the bound. False once the
  // relaxation budget is spent.
  bool Expand(int v);

  bool empty() const { return heap_.empty(); }
  Edge Pop() {
    std::pop_heap(heap_.begin(), heap_.end(), later_);
    const Edge e = heap_.back();
    heap_.pop_back();
    return e;
  }
  bool closed(int v) const { return closed_[static_cast<size_t>(v)] != 0; }
  void Close(int v) { closed_[static_cast<size_t>(v)] = 1; }
  void Settle(const Edge& e) {
    dist_[static_cast<size_t>(e.to)] = e.d;
    parent_[static_cast<size_t>(e.to)] = e.from;
  }
  Vec2 At(int v) const {
    return Vec2(nodes_.x[static_cast<size_t>(v)], nodes_.y[static_cast<size_t>(v)]);
  }
  // The path from src to v by the parents.
  void PathTo(int v, Polyline* out) const {
    out->clear();
    for (; v >= 0; v = parent_[static_cast<size_t>(v)]) out->push_back(At(v));
    std::reverse(out->begin(), out->end());
  }
  void AddCounts(CorridorStats* stats) const {
    stats->relaxations += relaxations_;
    stats->pushes += pushes_;
    stats->expansions += expansions_;
  }

 private:
  // The turn at a node: its incoming direction (ix, iy), its quadrant
  // (sx, sy) and the side of the incoming direction its obstacle is on. s
  // and g have no quadrant (any turn: corner false).
  struct Turn {
    bool corner;
    double ix, iy, sx, sy, side_in;
  };
  // Queues v's edges into the nodes [k0, k1) of one bucket.
  void RelaxBucket(int v, int k0, int k1, const Turn& turn);

  const BucketedNodes& nodes_;
  const CorridorLimits& limits_;
  const double limit_;
  const double max_edge2_;
  std::vector<double> dist_;
  std::vector<int> parent_;
  std::vector<uint8_t> closed_;
  std::vector<Edge> heap_;
  std::greater<Edge> later_;
  uint64_t relaxations_ = 0, pushes_ = 0, expansions_ = 0;
};

bool LazyCornerAstar::Expand(int v) {
  const BucketedNodes& nd = nodes_;
  closed_[static_cast<size_t>(v)] = 1;
  ++expansions_;
  const double dv = dist_[static_cast<size_t>(v)], vx = nd.x[static_cast<size_t>(v)],
               vy = nd.y[static_cast<size_t>(v)];
  const double room = limit_ - dv;
  // The turn at v: incoming direction (v - parent) and v's quadrant; s and
  // g have no quadrant (any turn).
  const bool corner = nd.qx[static_cast<size_t>(v)] != 0;
  const int pv = parent_[static_cast<size_t>(v)];
  const double ix = corner ? vx - nd.x[static_cast<size_t>(pv)] : 0,
               iy = corner ? vy - nd.y[static_cast<size_t>(pv)] : 0;
  const double sx = nd.qx[static_cast<size_t>(v)], sy = nd.qy[static_cast<size_t>(v)];
  const double side_in = ix * sy - iy * sx;
  const int side = nd.side;
  for (int by = 0; by < side; ++by) {
    const double ry0 = nd.y0 + by * nd.bh;
    const double gy = std::max({ry0 - vy, 0.0, vy - (ry0 + nd.bh)});
    if (gy >= room || gy > limits_.max_edge) continue;
    for (int bx = 0; bx < side; ++bx) {
      const int b = by * side + bx;
      const int k0 = nd.start[static_cast<size_t>(b)], k1 = nd.start[static_cast<size_t>(b) + 1];
      if (k0 == k1) continue;
      const double rx0 = nd.x0 + bx * nd.bw;
      const double gx = std::max({rx0 - vx, 0.0, vx - (rx0 + nd.bw)});
      if (std::max(gx, gy) + nd.bucket_to_goal[static_cast<size_t>(b)] >= room) continue;
      if (gx > limits_.max_edge) continue;
      if (corner && !ConeMeetsRect(rx0 - vx, ry0 - vy, rx0 + nd.bw - vx, ry0 + nd.bh - vy, sx, sy,
                                   ix, iy, side_in)) {
        continue;
      }
      RelaxBucket(v, k0, k1, Turn{corner, ix, iy, sx, sy, side_in});
    }
  }
  return relaxations_ <= limits_.max_relaxations;
}

void LazyCornerAstar::RelaxBucket(int v, int k0, int k1, const Turn& turn) {
  const bool corner = turn.corner;
  const double ix = turn.ix, iy = turn.iy, sx = turn.sx, sy = turn.sy, side_in = turn.side_in;
  const double* xs = nodes_.x.data();
  const double* ys = nodes_.y.data();
  const double* hs = nodes_.h.data();
  const double* qxs = nodes_.qx.data();
  const double* qys = nodes_.qy.data();
  const uint8_t* done = closed_.data();
  const double dv = dist_[static_cast<size_t>(v)], vx = xs[v], vy = ys[v];
  for (int w = k0; w < k1; ++w) {
    if (done[w]) continue;
    ++relaxations_;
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
    if (len2 > max_edge2_ && w != nodes_.dst) continue;
    const double d = dv + std::sqrt(len2);
    const double f = d + hs[w];
    if (f >= limit_) continue;
    heap_.push_back({d + limits_.weight * hs[w], d, v, w});
    std::push_heap(heap_.begin(), heap_.end(), later_);
    ++pushes_;
  }
}

// What testing a popped edge found.
enum class EdgeTest { kFree, kBlocked, kOutOfChecks };

// Tests the popped edges: first against the obstacles that blocked edges at
// either end, then (grids) a few samples, then the full test, counted
// against the check budget. Obstacles found blocking an edge are remembered
// at both ends.
class EdgeTester {
 public:
  EdgeTester(const CollisionChecker& checker, const ObstacleView* view, int nodes,
             uint64_t max_checks, CorridorStats* stats)
      : checker_(checker),
        view_(view),
        rect_(view != nullptr && view->is_rect()),
        grid_(view != nullptr && view->is_grid()),
        known_(view != nullptr ? nodes : 0),
        max_checks_(max_checks),
        stats_(stats) {}

  EdgeTest Test(int from, int to, const Vec2& a, const Vec2& b) {
    Box blocker;
    if (view_ != nullptr && known_.Block(from, to, a, b)) {
      ++stats_->quick_rejects;
      return EdgeTest::kBlocked;
    }
    if (grid_ && view_->SurelyBlocked(a, b, &blocker)) {
      ++stats_->quick_rejects;
      known_.Remember(from, blocker);
      known_.Remember(to, blocker);
      return EdgeTest::kBlocked;
    }
    if (++checks_ > max_checks_) return EdgeTest::kOutOfChecks;
    // Grids: the view's faster copy of the checker's test.
    bool found_blocker = false;
    const bool free = grid_   ? view_->SegmentFree(a, b, &blocker, &found_blocker)
                      : rect_ ? view_->SegmentFree(a, b, &blocker, &found_blocker)
                              : checker_.SegmentFree(a, b);
    if (free) return EdgeTest::kFree;
    ++stats_->failed;
    if (found_blocker) {
      known_.Remember(from, blocker);
      known_.Remember(to, blocker);
    }
    return EdgeTest::kBlocked;
  }

  uint64_t checks() const { return checks_; }

 private:
  const CollisionChecker& checker_;
  const ObstacleView* view_;
  const bool rect_, grid_;
  KnownBlockers known_;
  const uint64_t max_checks_;
  uint64_t checks_ = 0;
  CorridorStats* stats_;
};

}  // namespace

bool CorridorSearch(const std::vector<Corner>& corners, const CollisionChecker& checker,
                    const ObstacleView* view, const Vec2& s, const Vec2& g,
                    const CorridorLimits& limits, const StopCondition& stop, Polyline* out,
                    CorridorStats* stats) {
  const BucketedNodes nodes = BucketNodes(corners, s, g);
  LazyCornerAstar search(nodes, limits);
  EdgeTester tester(checker, view, nodes.n, limits.max_checks, stats);
  bool within_budget = search.Expand(nodes.src);
  uint64_t pops = 0;
  while (within_budget && !search.empty()) {
    if (++pops % 256 == 0) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        stats->stopped = why;
        break;
      }
    }
    const Edge e = search.Pop();
    if (search.closed(e.to)) continue;
    const EdgeTest test = tester.Test(e.from, e.to, search.At(e.from), search.At(e.to));
    if (test == EdgeTest::kOutOfChecks) break;
    if (test == EdgeTest::kBlocked) continue;
    search.Settle(e);
    if (e.to == nodes.dst) {
      search.Close(nodes.dst);
      break;
    }
    within_budget = search.Expand(e.to);
  }
  stats->collision_checks += tester.checks();
  search.AddCounts(stats);
  if (!search.closed(nodes.dst)) return false;
  search.PathTo(nodes.dst, out);
  return true;
}

}  // namespace dpnav::planning_internal
