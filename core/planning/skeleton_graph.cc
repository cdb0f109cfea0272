// SkeletonGraph's queries: attaching the start and goal to the skeleton
// (FindAttachments, WalkToSkeleton), the search over the graph and the
// path assembled from arc pieces. The build is in skeleton_graph_build.cc.
#include "core/planning/skeleton_graph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "core/planning/internal/skeleton_shared.h"

namespace dpnav {

using planning_internal::kBlock;
using planning_internal::kDi;
using planning_internal::kDj;
using planning_internal::kInf;
using planning_internal::SimplifyChain;

namespace {

// Calls visit(x, y) for each block of the square ring `ring` blocks away from
// block (bi, bj) (ring 0: that block).
template <typename Visit>
void ForRingBlocks(int bi, int bj, int ring, Visit&& visit) {
  if (ring == 0) {
    visit(bi, bj);
    return;
  }
  for (int x = bi - ring; x <= bi + ring; ++x) {
    visit(x, bj - ring);
    visit(x, bj + ring);
  }
  for (int y = bj - ring + 1; y <= bj + ring - 1; ++y) {
    visit(bi - ring, y);
    visit(bi + ring, y);
  }
}

}  // namespace

struct SkeletonGraph::Attachment {
  uint32_t ref = 0;  // Arc id or kLoneVertex | vertex.
  uint32_t pos = 0;  // Along the arc's chain.
  Vec2 point{0, 0};  // The skeleton pixel's centre.
  double dist = 0;   // Along the free segments from the query point to `point`.
  // Points strictly between the query point and `point` (a fallback walk),
  // in order from the query point, as a range of the scratch's via vector.
  uint32_t via_begin = 0, via_end = 0;

  // The attachment at `entry` reached by the walk pts (from the query point
  // to the entry's pixel), simplified to pts[keep]; its bends go to *via.
  static Attachment FromWalk(const IndexEntry& entry, const std::vector<Vec2>& pts,
                             const std::vector<uint32_t>& keep, std::vector<Vec2>* via) {
    Attachment att;
    att.ref = entry.ref;
    att.pos = entry.pos;
    att.point = pts.back();
    att.via_begin = static_cast<uint32_t>(via->size());
    Vec2 prev = pts.front();
    for (uint32_t k : keep) {
      att.dist += (pts[k] - prev).norm();
      prev = pts[k];
      if (k + 1 < pts.size()) via->push_back(pts[k]);
    }
    att.via_end = static_cast<uint32_t>(via->size());
    return att;
  }
};

struct SkeletonGraph::VirtualEdge {
  enum Kind : uint8_t { kTowardFrom, kTowardTo, kLone, kDirect };
  uint32_t vertex = 0;  // The real vertex at the edge's other end.
  double cost = 0;
  uint32_t att = 0;       // Index into the start's (or goal's) attachments.
  uint32_t att_goal = 0;  // kDirect: the goal's attachment.
  Kind kind = kLone;
};

struct SkeletonGraph::QueryScratch {
  // Per search node, valid when stamp == gen.
  struct Node {
    double g = 0;
    uint32_t parent = 0;
    int32_t edge = 0;  // >= 0 arc id; < 0: -1 - virtual edge index.
    uint32_t stamp = 0;
    uint32_t closed = 0;     // == gen once expanded.
    uint32_t goal_mark = 0;  // == gen when it has virtual edges to the goal.
  };
  std::vector<Node> nodes;
  uint32_t gen = 0;
  std::vector<std::pair<double, uint32_t>> heap;
  std::vector<Attachment> start_att, goal_att;
  std::vector<Vec2> start_via, goal_via;
  std::vector<VirtualEdge> start_edges, goal_edges;
  std::vector<std::pair<uint32_t, int32_t>> route;  // (node, edge), start to goal.

  void Prepare(size_t n) {
    if (nodes.size() < n) nodes.resize(n);
    if (++gen == 0) {  // Wrapped: forget every old stamp.
      for (Node& x : nodes) x.stamp = x.closed = x.goal_mark = 0;
      gen = 1;
    }
  }

  // The virtual edges from the start to the ends of its split arcs (or to its
  // lone vertices).
  void AddStartEdges(const SkeletonGraph& g) {
    using VE = VirtualEdge;
    for (uint32_t i = 0; i < start_att.size(); ++i) {
      const Attachment& a = start_att[i];
      if (a.ref & kLoneVertex) {
        start_edges.push_back(VE{a.ref & ~kLoneVertex, a.dist, i, 0, VE::kLone});
        continue;
      }
      const uint32_t n = g.ChainSize(a.ref);
      const bool loop = g.arcs_[a.ref].from == g.arcs_[a.ref].to;
      if (a.pos < n - 1 || loop) {
        start_edges.push_back(VE{g.arcs_[a.ref].from, a.dist + g.PieceLength(a.ref, a.pos, 0), i, 0,
                                 VE::kTowardFrom});
      }
      if (a.pos > 0) {
        start_edges.push_back(VE{g.arcs_[a.ref].to, a.dist + g.PieceLength(a.ref, a.pos, n - 1), i,
                                 0, VE::kTowardTo});
      }
    }
  }

  // The virtual edges from the ends of the goal's split arcs (or its lone
  // vertices) to the goal, marking those vertices; and the direct edges from
  // the start to the goal G along a shared arc.
  void AddGoalEdges(const SkeletonGraph& g, uint32_t G) {
    using VE = VirtualEdge;
    for (uint32_t i = 0; i < goal_att.size(); ++i) {
      const Attachment& a = goal_att[i];
      if (a.ref & kLoneVertex) {
        const uint32_t v = a.ref & ~kLoneVertex;
        goal_edges.push_back(VE{v, a.dist, i, 0, VE::kLone});
        nodes[v].goal_mark = gen;
      } else {
        const uint32_t n = g.ChainSize(a.ref);
        const bool loop = g.arcs_[a.ref].from == g.arcs_[a.ref].to;
        if (a.pos < n - 1 || loop) {
          const uint32_t v = g.arcs_[a.ref].from;
          goal_edges.push_back(
              VE{v, a.dist + g.PieceLength(a.ref, 0, a.pos), i, 0, VE::kTowardFrom});
          nodes[v].goal_mark = gen;
        }
        if (a.pos > 0) {
          const uint32_t v = g.arcs_[a.ref].to;
          goal_edges.push_back(
              VE{v, a.dist + g.PieceLength(a.ref, n - 1, a.pos), i, 0, VE::kTowardTo});
          nodes[v].goal_mark = gen;
        }
      }
      // Start and goal on the same arc (or lone vertex): along it directly.
      for (uint32_t j = 0; j < start_att.size(); ++j) {
        const Attachment& s = start_att[j];
        if (s.ref != a.ref) continue;
        const double along = (a.ref & kLoneVertex) ? 0 : g.PieceLength(a.ref, s.pos, a.pos);
        start_edges.push_back(VE{G, s.dist + along + a.dist, j, i, VE::kDirect});
      }
    }
  }

  // A* from S = |vertices| to G = S + 1 over the graph and the virtual edges;
  // on success the route is filled.
  PlanOutcome AStar(const SkeletonGraph& g, const Vec2& start, const Vec2& goal,
                    const StopCondition& stop, uint64_t* expanded) {
    using VE = VirtualEdge;
    const uint32_t nv = static_cast<uint32_t>(g.vertices_.size());
    const uint32_t S = nv, G = nv + 1;
    // The Euclidean heuristic is consistent: every edge costs at least the
    // straight distance between its ends.
    auto h = [&](uint32_t v) {
      return v < nv ? (g.vertices_[v] - goal).norm() : (v == G ? 0.0 : (start - goal).norm());
    };
    heap.clear();
    auto relax = [&](uint32_t v, double d, uint32_t from, int32_t edge) {
      Node& x = nodes[v];
      if (x.stamp != gen) {
        x.stamp = gen;
        x.g = kInf;
      }
      if (x.closed == gen || d >= x.g) return;
      x.g = d;
      x.parent = from;
      x.edge = edge;
      heap.push_back({d + h(v), v});
      std::push_heap(heap.begin(), heap.end(), std::greater<>());
    };
    relax(S, 0, S, 0);
    while (!heap.empty()) {
      const uint32_t u = heap.front().second;
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      heap.pop_back();
      if (nodes[u].closed == gen) continue;
      nodes[u].closed = gen;
      if ((++*expanded & 255) == 0 && stop.ShouldStop()) {
        return stop.Check() == StopReason::kCancelled ? PlanOutcome::kCancelled
                                                      : PlanOutcome::kDeadlineExceeded;
      }
      if (u == G) {
        route.clear();
        for (uint32_t v = G; v != S; v = nodes[v].parent) route.push_back({v, nodes[v].edge});
        std::reverse(route.begin(), route.end());
        return PlanOutcome::kOk;
      }
      const double gu = nodes[u].g;
      if (u == S) {
        for (uint32_t e = 0; e < start_edges.size(); ++e) {
          const VE& ve = start_edges[e];
          relax(ve.kind == VE::kDirect ? G : ve.vertex, ve.cost, S, -1 - static_cast<int32_t>(e));
        }
        continue;
      }
      for (uint32_t k = g.adj_start_[u]; k < g.adj_start_[u + 1]; ++k) {
        const AdjEntry& e = g.adj_[k];
        relax(e.other, gu + e.length, u, static_cast<int32_t>(e.arc));
      }
      if (nodes[u].goal_mark == gen) {
        for (uint32_t e = 0; e < goal_edges.size(); ++e) {
          const VE& ve = goal_edges[e];
          if (ve.vertex == u) relax(G, gu + ve.cost, u, -1 - static_cast<int32_t>(e));
        }
      }
    }
    return PlanOutcome::kNoPath;
  }

  // Attaches start and goal to the skeleton and searches; kNoPath when either
  // has no attachment.
  PlanOutcome AttachAndSearch(const SkeletonGraph& g, const Vec2& start, const Vec2& goal,
                              const CollisionChecker& checker, const StopCondition& stop,
                              uint64_t* checks, uint64_t* expanded) {
    const PlanOutcome stopped = stop.Check() == StopReason::kCancelled
                                    ? PlanOutcome::kCancelled
                                    : PlanOutcome::kDeadlineExceeded;
    // Attachments of p: visible skeleton pixels; when none is found within
    // kMaxMisses blocked candidates, the raster walk; when that fails too, the
    // visible search without the cap.
    constexpr int kMaxMisses = 256;
    auto attach = [&](const Vec2& p, std::vector<Attachment>* att, std::vector<Vec2>* via,
                      bool* walked) {
      bool capped = false;
      if (!g.FindAttachments(p, checker, stop, kMaxMisses, att, checks, &capped)) return false;
      if (!att->empty()) return true;
      *walked = true;
      if (!g.WalkToSkeleton(p, checker, stop, att, via, checks)) return false;
      if (!att->empty() || !capped) return true;
      return g.FindAttachments(p, checker, stop, -1, att, checks, &capped);
    };
    start_via.clear();
    goal_via.clear();
    bool walked_start = false, walked_goal = false;
    if (!attach(start, &start_att, &start_via, &walked_start) ||
        !attach(goal, &goal_att, &goal_via, &walked_goal)) {
      return stopped;
    }
    if (start_att.empty() || goal_att.empty()) return PlanOutcome::kNoPath;
    PlanOutcome outcome = g.Search(start, goal, stop, this, expanded);
    if (outcome != PlanOutcome::kNoPath || (walked_start && walked_goal)) return outcome;
    // The visible pixels may all lie in other raster components (seen through
    // gaps finer than a cell): walk the raster too and search again.
    if (!walked_start && !g.WalkToSkeleton(start, checker, stop, &start_att, &start_via, checks)) {
      return stopped;
    }
    if (!walked_goal && !g.WalkToSkeleton(goal, checker, stop, &goal_att, &goal_via, checks)) {
      return stopped;
    }
    return g.Search(start, goal, stop, this, expanded);
  }

  // Appends the found route's geometry, from the start's attachment to the
  // goal's, to *out.
  void AppendRoute(const SkeletonGraph& g, const CollisionChecker& checker, Polyline* path,
                   uint64_t* checks) const {
    using VE = VirtualEdge;
    Polyline& out = *path;
    auto start_prefix = [&](const Attachment& a) {
      out.insert(out.end(), start_via.begin() + a.via_begin, start_via.begin() + a.via_end);
      out.push_back(a.point);
    };
    auto goal_suffix = [&](const Attachment& a) {
      out.push_back(a.point);
      for (uint32_t k = a.via_end; k > a.via_begin; --k) out.push_back(goal_via[k - 1]);
    };
    const uint32_t S = static_cast<uint32_t>(g.vertices_.size()), G = S + 1;
    uint32_t at = S;
    for (const auto& [v, edge] : route) {
      if (at == S) {
        const VE& ve = start_edges[-1 - edge];
        const Attachment& a = start_att[ve.att];
        start_prefix(a);
        if (ve.kind == VE::kTowardFrom) {
          g.AppendPiece(a.ref, a.pos, 0, checker, &out, checks);
        } else if (ve.kind == VE::kTowardTo) {
          g.AppendPiece(a.ref, a.pos, g.ChainSize(a.ref) - 1, checker, &out, checks);
        } else if (ve.kind == VE::kDirect) {
          const Attachment& b = goal_att[ve.att_goal];
          if (!(a.ref & kLoneVertex)) g.AppendPiece(a.ref, a.pos, b.pos, checker, &out, checks);
          goal_suffix(b);
        }
      } else if (v == G) {
        const VE& ve = goal_edges[-1 - edge];
        const Attachment& a = goal_att[ve.att];
        if (ve.kind == VE::kTowardFrom) {
          g.AppendPiece(a.ref, 0, a.pos, checker, &out, checks);
        } else if (ve.kind == VE::kTowardTo) {
          g.AppendPiece(a.ref, g.ChainSize(a.ref) - 1, a.pos, checker, &out, checks);
        }
        goal_suffix(a);
      } else {
        const Arc& arc = g.arcs_[edge];
        if (arc.from == at) {
          out.insert(out.end(), arc.polyline.begin() + 1, arc.polyline.end());
        } else {
          out.insert(out.end(), arc.polyline.rbegin() + 1, arc.polyline.rend());
        }
      }
      at = v;
    }
  }
};

double SkeletonGraph::PieceLength(uint32_t arc, uint32_t k1, uint32_t k2) const {
  if (k1 == k2) return 0;
  if (k1 > k2) std::swap(k1, k2);
  const uint32_t* P = poly_pos_.data() + poly_start_[arc];
  const uint32_t m = poly_start_[arc + 1] - poly_start_[arc];
  const uint32_t i1 = static_cast<uint32_t>(std::upper_bound(P, P + m, k1) - P);
  const int64_t i2 = static_cast<int64_t>(std::lower_bound(P, P + m, k2) - P) - 1;
  const Vec2 a = ChainPoint(arc, k1), b = ChainPoint(arc, k2);
  if (static_cast<int64_t>(i1) > i2) return (b - a).norm();
  const Polyline& poly = arcs_[arc].polyline;
  const double* cum = poly_cum_.data() + poly_start_[arc];
  return (poly[i1] - a).norm() + (cum[i2] - cum[i1]) + (b - poly[i2]).norm();
}

void SkeletonGraph::AppendPiece(uint32_t arc, uint32_t k1, uint32_t k2,
                                const CollisionChecker& checker, Polyline* out,
                                uint64_t* checks) const {
  if (k1 == k2) return;
  const uint32_t lo = std::min(k1, k2), hi = std::max(k1, k2);
  const uint32_t* P = poly_pos_.data() + poly_start_[arc];
  const uint32_t m = poly_start_[arc + 1] - poly_start_[arc];
  const uint32_t i1 = static_cast<uint32_t>(std::upper_bound(P, P + m, lo) - P);
  const uint32_t i2e = static_cast<uint32_t>(std::lower_bound(P, P + m, hi) - P);  // Exclusive.
  // Waypoints (chain positions), in travel order; polyline segments between
  // two polyline points are free, other segments are checked.
  auto is_poly = [&](uint32_t k) { return std::binary_search(P, P + m, k); };
  std::vector<uint32_t> way;
  way.reserve(i2e > i1 ? i2e - i1 + 2 : 2);
  way.push_back(lo);
  for (uint32_t i = i1; i < i2e; ++i) way.push_back(P[i]);
  way.push_back(hi);
  if (k1 > k2) std::reverse(way.begin(), way.end());
  const Polyline& poly = arcs_[arc].polyline;
  for (size_t w = 1; w < way.size(); ++w) {
    const uint32_t u = way[w - 1], v = way[w];
    const bool u_poly = (u != lo && u != hi) || is_poly(u);
    const bool v_poly = (v != lo && v != hi) || is_poly(v);
    if (u_poly && v_poly) {
      out->push_back(poly[std::lower_bound(P, P + m, v) - P]);
      continue;
    }
    const Vec2 a = ChainPoint(arc, u), b = ChainPoint(arc, v);
    ++*checks;
    if (checker.SegmentFree(a, b)) {
      out->push_back(b);
      continue;
    }
    // Re-simplify the chain between u and v (adjacent chain pixels are free).
    std::vector<uint32_t> keep;
    const uint32_t n = (u < v ? v - u : u - v) + 1;
    auto pt = [&](uint32_t t) { return ChainPoint(arc, u < v ? u + t : u - t); };
    SimplifyChain(pt, n, simplify_tolerance_, checker, &keep, checks);
    for (uint32_t t : keep) out->push_back(pt(t));
  }
}

void SkeletonGraph::CellOf(const Vec2& p, int* i, int* j) const {
  Raster geom;
  geom.width = raster_width_;
  geom.height = raster_height_;
  geom.resolution = resolution_;
  geom.origin = origin_;
  geom.CellOf(p, i, j);
}

bool SkeletonGraph::FindAttachments(const Vec2& p, const CollisionChecker& checker,
                                    const StopCondition& stop, int max_misses,
                                    std::vector<Attachment>* out, uint64_t* checks,
                                    bool* capped) const {
  out->clear();
  *capped = false;
  int misses = 0;
  if (entries_.empty()) return true;
  // Candidates (distance, entry) not yet tested; pool[head..] is sorted.
  static thread_local std::vector<std::pair<double, uint32_t>> pool;
  static thread_local std::vector<uint32_t> used;
  pool.clear();
  used.clear();
  size_t head = 0;
  int ci, cj;
  CellOf(p, &ci, &cj);
  const int bi = ci / kBlock, bj = cj / kBlock;
  const double block_w = kBlock * resolution_;
  const int max_ring = std::max({bi, bj, blocks_x_ - 1 - bi, blocks_y_ - 1 - bj});
  double limit = kInf;
  auto add_block = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= blocks_x_ || y >= blocks_y_) return;
    const size_t b = static_cast<size_t>(y) * blocks_x_ + x;
    for (uint32_t k = block_start_[b]; k < block_start_[b + 1]; ++k) {
      const IndexEntry& e = entries_[k];
      const double d = (EntryPoint(e) - p).norm();
      if (d <= limit) pool.push_back({d, k});
    }
  };
  int extra_checks = 0;
  uint64_t tested = 0;
  for (int ring = 0;; ++ring) {
    const size_t old_size = pool.size();
    if (ring <= max_ring) ForRingBlocks(bi, bj, ring, add_block);
    std::sort(pool.begin() + static_cast<ptrdiff_t>(old_size), pool.end());
    std::inplace_merge(pool.begin() + static_cast<ptrdiff_t>(head),
                       pool.begin() + static_cast<ptrdiff_t>(old_size), pool.end());
    // Every entry not yet seen is at least this far away.
    const double bound = ring < max_ring ? ring * block_w : kInf;
    while (head < pool.size() && pool[head].first <= bound) {
      const auto [d, k] = pool[head++];
      if (d > limit) return true;
      const IndexEntry& e = entries_[k];
      if (std::find(used.begin(), used.end(), e.ref) != used.end()) continue;
      if (!out->empty() && ++extra_checks > 48) return true;
      if ((++tested & 63) == 0 && stop.ShouldStop()) return false;
      const Vec2 q = EntryPoint(e);
      ++*checks;
      if (!checker.SegmentFree(p, q)) {
        if (out->empty() && max_misses >= 0 && ++misses > max_misses) {
          *capped = true;
          return true;
        }
        continue;
      }
      used.push_back(e.ref);
      Attachment att;
      att.ref = e.ref;
      att.pos = e.pos;
      att.point = q;
      att.dist = d;
      out->push_back(att);
      // Further candidates only from the neighbourhood of the nearest one.
      if (out->size() == 1) limit = 2 * d + 4 * resolution_;
      if (static_cast<int>(out->size()) >= attach_candidates_) return true;
    }
    if (bound > limit || (ring >= max_ring && head == pool.size())) return true;
  }
}

bool SkeletonGraph::WalkToSkeleton(const Vec2& p, const CollisionChecker& checker,
                                   const StopCondition& stop, std::vector<Attachment>* out,
                                   std::vector<Vec2>* via, uint64_t* checks) const {
  if (entries_.empty()) return true;
  static thread_local absl::flat_hash_map<uint32_t, uint32_t> parent;
  static thread_local std::vector<uint32_t> queue;
  parent.clear();
  queue.clear();
  const int W = raster_width_, H = raster_height_;
  auto cell_id = [W](int i, int j) { return static_cast<uint32_t>(j) * W + i; };
  int ci, cj;
  CellOf(p, &ci, &cj);
  // Seeds: free cells near p whose centre p sees.
  for (int dj = -2; dj <= 2; ++dj) {
    for (int di = -2; di <= 2; ++di) {
      const int i = ci + di, j = cj + dj;
      if (i < 0 || j < 0 || i >= W || j >= H || !Bit(free_bits_, cell_id(i, j))) continue;
      ++*checks;
      if (!checker.SegmentFree(p, CellCenter(cell_id(i, j)))) continue;
      parent[cell_id(i, j)] = cell_id(i, j);
      queue.push_back(cell_id(i, j));
    }
  }
  // Free raster steps between adjacent cells are free in the exact map.
  constexpr size_t kMaxWalk = size_t{1} << 22;
  uint32_t found = UINT32_MAX;
  for (size_t head = 0; head < queue.size() && head < kMaxWalk; ++head) {
    if ((head & 1023) == 1023 && stop.ShouldStop()) return false;
    const uint32_t c = queue[head];
    if (Bit(skeleton_bits_, c)) {
      found = c;
      break;
    }
    const int i = static_cast<int>(c % W), j = static_cast<int>(c / W);
    for (int k = 0; k < 8; ++k) {
      const int ii = i + kDi[k], jj = j + kDj[k];
      if (ii < 0 || jj < 0 || ii >= W || jj >= H) continue;
      const uint32_t n = cell_id(ii, jj);
      if (!Bit(free_bits_, n) || parent.contains(n)) continue;
      if (diagonal_pinch_blocked_ && kDi[k] != 0 && kDj[k] != 0 &&
          !Bit(free_bits_, cell_id(ii, j)) && !Bit(free_bits_, cell_id(i, jj))) {
        continue;
      }
      parent[n] = c;
      queue.push_back(n);
    }
  }
  if (found == UINT32_MAX) return true;
  std::vector<Vec2> pts;
  for (uint32_t c = found;; c = parent[c]) {
    pts.push_back(CellCenter(c));
    if (parent[c] == c) break;
  }
  pts.push_back(p);
  std::reverse(pts.begin(), pts.end());  // p, seed, ..., skeleton pixel.
  std::vector<uint32_t> keep;
  SimplifyChain([&](uint32_t k) { return pts[k]; }, static_cast<uint32_t>(pts.size()),
                simplify_tolerance_, checker, &keep, checks);
  // The index entry of the skeleton pixel reached.
  const uint32_t fi = found % W, fj = found / W;
  const size_t b = static_cast<size_t>(fj / kBlock) * blocks_x_ + fi / kBlock;
  const IndexEntry* entry = nullptr;
  for (uint32_t k = block_start_[b]; k < block_start_[b + 1]; ++k) {
    if (entries_[k].i == fi && entries_[k].j == fj) entry = &entries_[k];
  }
  if (entry == nullptr) return true;  // Cannot happen: the bit came from an entry.
  out->push_back(Attachment::FromWalk(*entry, pts, keep, via));
  return true;
}

PlanOutcome SkeletonGraph::Search(const Vec2& start, const Vec2& goal, const StopCondition& stop,
                                  QueryScratch* scp, uint64_t* expanded) const {
  QueryScratch& sc = *scp;
  const uint32_t nv = static_cast<uint32_t>(vertices_.size());
  sc.Prepare(nv + 2);
  // Virtual edges of the split arcs.
  sc.start_edges.clear();
  sc.goal_edges.clear();
  sc.AddStartEdges(*this);
  sc.AddGoalEdges(*this, nv + 1);
  return sc.AStar(*this, start, goal, stop, expanded);
}

PlanOutcome SkeletonGraph::ShortestPath(const Vec2& start, const Vec2& goal,
                                        const CollisionChecker& checker, const StopCondition& stop,
                                        Polyline* path, PlanCounters* counters) const {
  path->clear();
  PlanCounters local;
  PlanCounters* ctr = counters ? counters : &local;
  ++ctr->collision_checks;
  if (checker.SegmentFree(start, goal)) {
    *path = {start, goal};
    return PlanOutcome::kOk;
  }
  static thread_local QueryScratch sc;
  uint64_t checks = 0, expanded = 0;
  const PlanOutcome outcome =
      sc.AttachAndSearch(*this, start, goal, checker, stop, &checks, &expanded);
  ctr->expanded_nodes += expanded;
  if (outcome != PlanOutcome::kOk) {
    ctr->collision_checks += checks;
    if (outcome == PlanOutcome::kDeadlineExceeded || outcome == PlanOutcome::kCancelled) {
      return stop.Check() == StopReason::kCancelled ? PlanOutcome::kCancelled
                                                    : PlanOutcome::kDeadlineExceeded;
    }
    return outcome;
  }
  // The route's geometry.
  Polyline& out = *path;
  out.push_back(start);
  sc.AppendRoute(*this, checker, &out, &checks);
  out.push_back(goal);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.size() == 1) out.push_back(goal);
  ctr->collision_checks += checks;
  return PlanOutcome::kOk;
}

}  // namespace dpnav
