#include "core/planning/visibility_graph.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/planning/internal/visibility_grid.h"
#include "core/planning/internal/visibility_sweep.h"
#include "core/planning/internal/visibility_tangent.h"

namespace dpnav {
namespace {

using planning_internal::LocalBlocking;
using planning_internal::Taut;

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

absl::Status StopStatus(StopReason why) {
  return why == StopReason::kCancelled
             ? absl::CancelledError("visibility graph build cancelled")
             : absl::DeadlineExceededError("visibility graph build ran out of time");
}

PlanOutcome StopOutcome(StopReason why) {
  return why == StopReason::kCancelled ? PlanOutcome::kCancelled : PlanOutcome::kDeadlineExceeded;
}

absl::Status TooManyNodes(size_t n) {
  return absl::ResourceExhaustedError(absl::StrCat(
      "visibility graph: ", n, " corner nodes exceed the limit of ", VisibilityGraph::kMaxNodes));
}

// A uniform bucket grid over the rectangles, to find the boxes whose closure
// holds a given corner without scanning them all.
class BoxBuckets {
 public:
  BoxBuckets(const std::vector<Box>& boxes, const Box& bounds) : boxes_(boxes), bounds_(bounds) {
    const int side =
        std::clamp(static_cast<int>(std::sqrt(static_cast<double>(boxes.size()))) + 1, 1, 512);
    n_ = side;
    bw_ = std::max(bounds.Width(), 1e-300) / n_;
    bh_ = std::max(bounds.Height(), 1e-300) / n_;
    std::vector<uint32_t> count(static_cast<size_t>(n_) * n_ + 1, 0);
    ForEachBucket([&](size_t b, uint32_t) { ++count[b + 1]; });
    for (size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
    start_ = count;
    items_.resize(count.back());
    ForEachBucket([&](size_t b, uint32_t k) { items_[count[b]++] = k; });
  }

  template <typename F>
  void ForBoxesAt(const Vec2& p, F&& f) const {
    const size_t b = static_cast<size_t>(Row(p.y())) * n_ + Col(p.x());
    for (uint32_t k = start_[b]; k < start_[b + 1]; ++k) f(boxes_[items_[k]]);
  }

 private:
  int Col(double x) const {
    return std::clamp(static_cast<int>(std::floor((x - bounds_.min.x()) / bw_)), 0, n_ - 1);
  }
  int Row(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - bounds_.min.y()) / bh_)), 0, n_ - 1);
  }
  template <typename F>
  void ForEachBucket(F&& f) const {
    for (uint32_t k = 0; k < boxes_.size(); ++k) {
      const Box& b = boxes_[k];
      for (int j = Row(b.min.y()); j <= Row(b.max.y()); ++j)
        for (int i = Col(b.min.x()); i <= Col(b.max.x()); ++i)
          f(static_cast<size_t>(j) * n_ + i, k);
    }
  }

  const std::vector<Box>& boxes_;
  Box bounds_;
  int n_ = 1;
  double bw_ = 1, bh_ = 1;
  std::vector<uint32_t> start_;
  std::vector<uint32_t> items_;
};

// Corner nodes of a rectangle world: the convex corners of the union of the
// closed boxes and the map's outside (four blocked half-planes), i.e. box
// corners inside the map around which exactly one quadrant is blocked. A
// corner where pieces meet (two or more quadrants blocked) is no corner of
// the union, and a pinch (two diagonal ones) is not even free.
void RectNodes(const RectWorld& world, std::vector<Vec2>* nodes, std::vector<uint8_t>* quads) {
  std::vector<Box> boxes;
  boxes.reserve(world.obstacles.size());
  for (const Box& b : world.obstacles) {
    // Degenerate boxes have no interior and never block (as in collision.cc).
    if (b.Width() > 0 && b.Height() > 0) boxes.push_back(b);
  }
  const Box bounds{world.origin, world.origin + Vec2(world.width, world.height)};
  std::vector<Vec2> corners;
  corners.reserve(boxes.size() * 4);
  for (const Box& b : boxes) {
    for (const Vec2& c : {b.min, Vec2(b.max.x(), b.min.y()), b.max, Vec2(b.min.x(), b.max.y())}) {
      if (bounds.ContainsClosed(c)) corners.push_back(c);
    }
  }
  auto less = [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  std::sort(corners.begin(), corners.end(), less);
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());

  const Box outside[4] = {
      Box{Vec2(-kInf, -kInf), Vec2(bounds.min.x(), kInf)},
      Box{Vec2(bounds.max.x(), -kInf), Vec2(kInf, kInf)},
      Box{Vec2(-kInf, -kInf), Vec2(kInf, bounds.min.y())},
      Box{Vec2(-kInf, bounds.max.y()), Vec2(kInf, kInf)},
  };
  BoxBuckets buckets(boxes, bounds);
  for (const Vec2& c : corners) {
    LocalBlocking lb;
    for (const Box& o : outside) lb.AddBox(o, c);
    buckets.ForBoxesAt(c, [&](const Box& b) { lb.AddBox(b, c); });
    const uint8_t q = lb.quadrants;
    if (lb.interior || __builtin_popcount(q) != 1) continue;
    nodes->push_back(c);
    quads->push_back(q);
  }
}

// The grid nodes' tangent quadrants and the lists GridPairs enumerates
// candidates from. Nodes are in row-major order (y, then x). Per family
// (k & 1): node ids and row offsets; all nodes: row offsets; columns: ids
// sorted by (x, y).
struct GridIndex {
  std::vector<int> kind;
  std::vector<uint32_t> fam[2];
  std::vector<uint32_t> fam_row[2];
  std::vector<uint32_t> row_start, col_start;
  std::vector<uint32_t> col, col_pos;
};

GridIndex IndexGrid(const planning_internal::PaddedGrid& grid,
                    const std::vector<std::pair<int, int>>& lattice,
                    const std::vector<uint8_t>& quads) {
  const uint32_t n = static_cast<uint32_t>(lattice.size());
  const int rows = grid.height() + 1, cols = grid.width() + 1;
  GridIndex idx;
  std::vector<int>& kind = idx.kind;
  kind.resize(n);
  for (uint32_t v = 0; v < n; ++v) kind[v] = __builtin_ctz(quads[v]);
  auto& fam = idx.fam;
  auto& fam_row = idx.fam_row;
  std::vector<uint32_t>& row_start = idx.row_start;
  row_start.assign(rows + 1, 0);
  for (int f = 0; f < 2; ++f) fam_row[f].assign(rows + 1, 0);
  std::vector<uint32_t>& col_start = idx.col_start;
  col_start.assign(cols + 1, 0);
  for (uint32_t v = 0; v < n; ++v) {
    const int f = kind[v] & 1;
    fam[f].push_back(v);
    ++fam_row[f][lattice[v].second + 1];
    ++row_start[lattice[v].second + 1];
    ++col_start[lattice[v].first + 1];
  }
  for (int y = 0; y < rows; ++y) {
    row_start[y + 1] += row_start[y];
    for (int f = 0; f < 2; ++f) fam_row[f][y + 1] += fam_row[f][y];
  }
  for (int x = 0; x < cols; ++x) col_start[x + 1] += col_start[x];
  idx.col.resize(n);
  idx.col_pos.resize(n);
  std::vector<uint32_t> fill(col_start.begin(), col_start.end() - 1);
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t at = fill[lattice[v].first]++;
    idx.col[at] = v;
    idx.col_pos[v] = at;
  }
  return idx;
}

// The lattice points strictly between (xa, ya) and b are free vertices (no
// pinch, not surrounded).
bool LatticePointsFree(const planning_internal::PaddedGrid& grid, int xa, int ya,
                       std::pair<int, int> b) {
  const int dx = b.first - xa, dy = b.second - ya;
  const int g = std::gcd(std::abs(dx), std::abs(dy));
  for (int k = 1; k < g; ++k) {
    if (!grid.VertexFree(xa + k * (dx / g), ya + k * (dy / g))) return false;
  }
  return true;
}

// The visible, tangent pairs of grid nodes. Each grid node has exactly one
// tangent quadrant k, and planning_internal::Taut allows a pair (a below b, or left of
// it in the same row) only in these cases (u = b - a):
//   dx < 0 < dy: k_a and k_b in {0, 2};   dx > 0, dy > 0: both in {1, 3};
//   dx = 0 < dy: k_a in {0, 1}, k_b in {2, 3};
//   dy = 0 < dx: k_a in {0, 3}, k_b in {1, 2}.
// So the candidates are enumerated from row and column lists instead of
// testing all n^2 / 2 pairs: the diagonal ones by a row sweep from each node
// (internal/visibility_sweep.h), which meets only the obstacles in view. On
// rows and columns most candidates are blocked, and the cell that blocked
// one often blocks the next, so a few recent blockers are tried (an exact
// integer test) before walking a segment.
template <typename AddPair>
absl::Status GridPairs(const planning_internal::PaddedGrid& grid,
                       const std::vector<std::pair<int, int>>& lattice,
                       const std::vector<uint8_t>& quads, const StopCondition& stop,
                       AddPair&& add_pair) {
  const uint32_t n = static_cast<uint32_t>(lattice.size());
  const GridIndex idx = IndexGrid(grid, lattice, quads);
  const std::vector<int>& kind = idx.kind;
  const auto& fam = idx.fam;
  const auto& fam_row = idx.fam_row;
  const std::vector<uint32_t>& row_start = idx.row_start;
  const std::vector<uint32_t>& col_start = idx.col_start;
  const std::vector<uint32_t>& col = idx.col;
  const std::vector<uint32_t>& col_pos = idx.col_pos;

  planning_internal::UpwardSweep sweep(grid, lattice);
  planning_internal::RecentBlockingCells blockers;
  int xa = 0, ya = 0;
  uint32_t a = 0;
  auto try_pair = [&](uint32_t b) -> absl::Status {
    const auto [xb, yb] = lattice[b];
    if (blockers.Block(xa, ya, xb, yb)) return absl::OkStatus();
    std::pair<int, int> blocker{std::numeric_limits<int>::min(), 0};
    if (grid.OpenSegmentFree(xa, ya, xb, yb, &blocker)) return add_pair(a, b);
    if (blocker.first != std::numeric_limits<int>::min()) blockers.Add(blocker);
    return absl::OkStatus();
  };

  for (a = 0; a < n; ++a) {
    if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
    xa = lattice[a].first;
    ya = lattice[a].second;
    const int ka = kind[a];
    const int f = ka & 1;
    // Diagonal pairs: rows above, left of a (family 0) or right of it
    // (family 1), by the sweep; the pairs it leaves cross no blocked cell
    // interior, so only their lattice points on the way remain to be tested.
    if (absl::Status s = sweep.ForUnshaded(xa, ya, f == 1, fam[f], fam_row[f],
                                           [&](uint32_t b) -> absl::Status {
                                             if (!LatticePointsFree(grid, xa, ya, lattice[b])) {
                                               return absl::OkStatus();
                                             }
                                             return add_pair(a, b);
                                           });
        !s.ok()) {
      return s;
    }
    // The same row, to the right.
    if (ka == 0 || ka == 3) {
      blockers.size = 0;
      for (uint32_t b = a + 1; b < row_start[ya + 1]; ++b) {
        if (kind[b] != 1 && kind[b] != 2) continue;
        if (absl::Status s = try_pair(b); !s.ok()) return s;
      }
    }
    // The same column, above.
    if (ka == 0 || ka == 1) {
      blockers.size = 0;
      for (uint32_t k = col_pos[a] + 1; k < col_start[xa + 1]; ++k) {
        const uint32_t b = col[k];
        if (kind[b] != 2 && kind[b] != 3) continue;
        if (absl::Status s = try_pair(b); !s.ok()) return s;
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<VisibilityGraph> VisibilityGraph::Build(const Map& map,
                                                       const CollisionChecker& checker,
                                                       const StopCondition& stop) {
  if (absl::Status s = ValidateMap(map); !s.ok()) return s;
  VisibilityGraph g;
  const auto* grid = std::get_if<OccupancyGrid>(&map);
  std::unique_ptr<planning_internal::PaddedGrid> padded;
  std::vector<std::pair<int, int>> lattice;  // Grid nodes' vertex indices.
  if (grid == nullptr) {
    RectNodes(std::get<RectWorld>(map), &g.nodes_, &g.quadrants_);
  } else {
    padded = std::make_unique<planning_internal::PaddedGrid>(*grid);
    for (int j = 0; j <= grid->height; ++j) {
      if ((j & 63) == 0) {
        if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
      }
      for (int i = 0; i <= grid->width; ++i) {
        if (padded->BlockedAround(i, j) != 1) continue;
        // The one blocked cell is the tangent quadrant.
        const uint8_t q = padded->Blocked(i, j)           ? 1
                          : padded->Blocked(i - 1, j)     ? 2
                          : padded->Blocked(i - 1, j - 1) ? 4
                                                          : 8;
        if (g.nodes_.size() >= kMaxNodes) return TooManyNodes(g.nodes_.size() + 1);
        // The same formula as OccupancyGrid::CellBox, so nodes are cell corners exactly.
        g.nodes_.push_back(grid->origin + Vec2(i * grid->resolution, j * grid->resolution));
        g.quadrants_.push_back(q);
        lattice.emplace_back(i, j);
      }
    }
  }
  const size_t n = g.nodes_.size();
  if (n > kMaxNodes) return TooManyNodes(n);

  // Candidate pairs: tangent at both ends (cheap sign tests) before the
  // visibility test.
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  auto add_pair = [&](uint32_t a, uint32_t b) -> absl::Status {
    if (2 * (pairs.size() + 1) > kMaxEdges) {
      return absl::ResourceExhaustedError(
          absl::StrCat("visibility graph: more than ", kMaxEdges / 2, " edges (", n, " nodes)"));
    }
    pairs.emplace_back(a, b);
    return absl::OkStatus();
  };
  if (grid != nullptr) {
    if (absl::Status s = GridPairs(*padded, lattice, g.quadrants_, stop, add_pair); !s.ok()) {
      return s;
    }
  }
  for (uint32_t a = 0; a < n && grid == nullptr; ++a) {
    if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
    const uint8_t qa = g.quadrants_[a];
    for (uint32_t b = a + 1; b < n; ++b) {
      const Vec2 u = g.nodes_[b] - g.nodes_[a];
      if (!Taut(qa, u) || !Taut(g.quadrants_[b], -u)) continue;
      if (!checker.SegmentFree(g.nodes_[a], g.nodes_[b])) continue;
      if (absl::Status s = add_pair(a, b); !s.ok()) return s;
    }
  }

  // CSR, both directions.
  g.edge_start_.assign(n + 1, 0);
  for (const auto& [a, b] : pairs) {
    ++g.edge_start_[a + 1];
    ++g.edge_start_[b + 1];
  }
  for (size_t k = 1; k <= n; ++k) g.edge_start_[k] += g.edge_start_[k - 1];
  g.edge_to_.resize(pairs.size() * 2);
  g.edge_len_.resize(pairs.size() * 2);
  std::vector<uint32_t> fill(g.edge_start_.begin(), g.edge_start_.end() - 1);
  for (const auto& [a, b] : pairs) {
    const double len = (g.nodes_[b] - g.nodes_[a]).norm();
    g.edge_to_[fill[a]] = b;
    g.edge_len_[fill[a]++] = len;
    g.edge_to_[fill[b]] = a;
    g.edge_len_[fill[b]++] = len;
  }
  return g;
}

VisibilityGraph VisibilityGraph::FromParts(std::vector<Vec2> nodes, std::vector<uint8_t> quadrants,
                                           std::vector<uint32_t> edge_start,
                                           std::vector<uint32_t> edge_to) {
  VisibilityGraph g;
  g.nodes_ = std::move(nodes);
  g.quadrants_ = std::move(quadrants);
  g.edge_start_ = std::move(edge_start);
  g.edge_to_ = std::move(edge_to);
  g.edge_len_.resize(g.edge_to_.size());
  for (size_t v = 0; v + 1 < g.edge_start_.size(); ++v) {
    for (uint32_t e = g.edge_start_[v]; e < g.edge_start_[v + 1]; ++e) {
      g.edge_len_[e] = (g.nodes_[g.edge_to_[e]] - g.nodes_[v]).norm();
    }
  }
  return g;
}

size_t VisibilityGraph::num_edges() const { return edge_to_.size() / 2; }

size_t VisibilityGraph::BytesHeld() const {
  return nodes_.capacity() * sizeof(Vec2) + quadrants_.capacity() +
         edge_start_.capacity() * sizeof(uint32_t) + edge_to_.capacity() * sizeof(uint32_t) +
         edge_len_.capacity() * sizeof(double);
}

namespace {

// Per-thread search state, reused across queries (and graphs): entries are
// valid only when their stamp is the current query's.
//
// The search is A* with lazily checked edges: the start's and the goal's
// edges go into the heap unchecked (only tangent-pruned) and are tested for
// visibility when they are popped, so a query tests the few that could be on
// a path shorter than the answer instead of all of them. Graph edges were
// checked when the graph was built.
struct SearchScratch {
  struct Item {
    double f;
    double g;
    uint32_t node;
    uint32_t parent;
    bool unchecked;  // The segment parent -> node still needs its visibility test.
    bool operator>(const Item& o) const { return f > o.f; }
  };
  std::vector<double> best;      // Lowest g of a checked entry pushed so far.
  std::vector<uint32_t> parent;  // Of closed nodes.
  std::vector<uint32_t> seen;    // Stamp: best valid.
  std::vector<uint32_t> closed;  // Stamp: expanded (parent valid).
  std::vector<Item> heap;
  uint32_t stamp = 0;

  void Reset(size_t n) {
    if (best.size() < n) {
      best.resize(n);
      parent.resize(n);
      seen.resize(n, 0);
      closed.resize(n, 0);
    }
    if (++stamp == 0) {
      std::fill(seen.begin(), seen.end(), 0);
      std::fill(closed.begin(), closed.end(), 0);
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
    Item it = heap.back();
    heap.pop_back();
    return it;
  }
};

SearchScratch& ThreadScratch() {
  thread_local SearchScratch scratch;
  return scratch;
}

constexpr uint32_t kPollEvery = 256;

// The start's edges, unchecked, into the heap: to every node, tangent at the
// node's end (a node on the start itself needs neither tangency nor a test).
void SeedStartEdges(const std::vector<Vec2>& nodes, const std::vector<uint8_t>& quadrants,
                    const Vec2& start, const Vec2& goal, SearchScratch* s) {
  const uint32_t n = static_cast<uint32_t>(nodes.size());
  for (uint32_t q = 0; q < n; ++q) {
    const Vec2 d = start - nodes[q];
    const bool on_start = d.x() == 0 && d.y() == 0;
    if (!on_start && !Taut(quadrants[q], d)) continue;
    const double g = on_start ? 0.0 : d.norm();
    const double h = (nodes[q] - goal).norm();
    s->heap.push_back({g + h, g, q, kNone, !on_start});  // Heapified below, in O(n).
  }
  std::make_heap(s->heap.begin(), s->heap.end(), std::greater<SearchScratch::Item>());
}

// The path from the closed goal node back to the start, reversed;
// coincident points (start or goal on a node) collapse.
void TracePath(const std::vector<Vec2>& nodes, const SearchScratch& s, uint32_t goal_id,
               const Vec2& start, const Vec2& goal, Polyline* path) {
  Polyline rev{goal};
  for (uint32_t v = s.parent[goal_id]; v != kNone; v = s.parent[v]) {
    if (nodes[v] != rev.back()) rev.push_back(nodes[v]);
  }
  if (start != rev.back()) rev.push_back(start);
  path->assign(rev.rbegin(), rev.rend());
}

}  // namespace

PlanOutcome VisibilityGraph::ShortestPath(const Vec2& start, const Vec2& goal,
                                          const CollisionChecker& checker,
                                          const StopCondition& stop, Polyline* path,
                                          PlanCounters* counters) const {
  path->clear();
  uint64_t checks = 0, expanded = 0;
  auto finish = [&](PlanOutcome o) {
    if (counters != nullptr) {
      counters->collision_checks += checks;
      counters->expanded_nodes += expanded;
    }
    return o;
  };
  ++checks;
  if (checker.SegmentFree(start, goal)) {
    *path = {start, goal};
    return finish(PlanOutcome::kOk);
  }
  const uint32_t n = static_cast<uint32_t>(nodes_.size());
  if (n == 0) return finish(PlanOutcome::kNoPath);
  SearchScratch& s = ThreadScratch();
  s.Reset(n + 1);
  const uint32_t goal_id = n;
  auto h = [&](uint32_t v) { return (nodes_[v] - goal).norm(); };
  auto pos = [&](uint32_t v) -> const Vec2& { return v == goal_id ? goal : nodes_[v]; };

  SeedStartEdges(nodes_, quadrants_, start, goal, &s);

  // A* (the Euclidean heuristic is consistent, so a node's first checked pop
  // is its shortest distance).
  uint32_t pops = 0;
  bool found = false;
  while (!s.heap.empty()) {
    if (pops++ % kPollEvery == 0) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) return finish(StopOutcome(why));
    }
    const SearchScratch::Item it = s.Pop();
    const uint32_t v = it.node;
    if (s.Closed(v)) continue;
    if (it.unchecked) {
      const Vec2& from = it.parent == kNone ? start : nodes_[it.parent];
      ++checks;
      if (!checker.SegmentFree(from, pos(v))) continue;
    }
    s.closed[v] = s.stamp;
    s.parent[v] = it.parent;
    if (v == goal_id) {
      found = true;
      break;
    }
    ++expanded;
    const double gv = it.g;
    const Vec2 dg = goal - nodes_[v];
    if ((dg.x() == 0 && dg.y() == 0)) {
      s.Push({gv, gv, goal_id, v, false});
    } else if (Taut(quadrants_[v], dg)) {
      const double to_goal = gv + dg.norm();
      s.Push({to_goal, to_goal, goal_id, v, true});
    }
    for (uint32_t e = edge_start_[v]; e < edge_start_[v + 1]; ++e) {
      const uint32_t w = edge_to_[e];
      if (s.Closed(w)) continue;
      const double gw = gv + edge_len_[e];
      if (gw < s.Best(w)) s.Push({gw + h(w), gw, w, v, false});
    }
  }
  if (!found) return finish(PlanOutcome::kNoPath);

  TracePath(nodes_, s, goal_id, start, goal, path);
  return finish(PlanOutcome::kOk);
}

}  // namespace dpnav
