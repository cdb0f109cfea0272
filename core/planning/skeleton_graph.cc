#include "core/planning/skeleton_graph.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/planning/thinning.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dpnav {
namespace {

constexpr int kBlock = 16;  // Cells per side of a spatial-index block.
constexpr double kInf = std::numeric_limits<double>::infinity();

// Per-pixel flags while the graph is extracted.
constexpr uint8_t kSk = 1;       // Skeleton pixel.
constexpr uint8_t kNode = 2;     // Degree != 2 (or the vertex put on a cycle).
constexpr uint8_t kVisited = 4;  // Chain pixel already on an arc.
constexpr uint8_t kIndexed = 8;  // Already in the spatial index.

const int kDi[8] = {0, 1, 1, 1, 0, -1, -1, -1};
const int kDj[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

absl::Status StopStatus(const StopCondition& stop, absl::string_view what) {
  if (stop.Check() == StopReason::kCancelled) {
    return absl::CancelledError(absl::StrCat(what, " cancelled"));
  }
  return absl::DeadlineExceededError(absl::StrCat(what, ": deadline exceeded"));
}

double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// Douglas-Peucker over points pt(0..n-1) where consecutive points are joined
// by free segments: a range is replaced by its chord only when every point is
// within `eps` of it AND the chord is free; otherwise it is split at the
// farthest point. Appends the kept indices after 0, up to n - 1, in order.
template <class PointFn>
void SimplifyChain(PointFn pt, uint32_t n, double eps, const CollisionChecker& checker,
                   std::vector<uint32_t>* keep, uint64_t* checks) {
  if (n < 2) return;
  std::vector<std::pair<uint32_t, uint32_t>> stack;
  stack.push_back({0, n - 1});
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a >= 2) {
      const Vec2 pa = pt(a), pb = pt(b);
      double worst = -1;
      uint32_t split = a + (b - a) / 2;
      for (uint32_t k = a + 1; k < b; ++k) {
        const double d = PointSegmentDistance(pt(k), pa, pb);
        if (d > worst) {
          worst = d;
          split = k;
        }
      }
      bool accept = false;
      if (worst <= eps) {
        ++*checks;
        accept = checker.SegmentFree(pa, pb);
        if (!accept && worst <= 0) split = a + (b - a) / 2;
      }
      if (!accept) {
        stack.push_back({split, b});
        stack.push_back({a, split});
        continue;
      }
    }
    keep->push_back(b);
  }
}

// Bit b of word w = (v[64 w + b] != 0); 16 bytes at a time where SSE2 is.
std::vector<uint64_t> PackNonZero(const std::vector<uint8_t>& v) {
  const size_t n = v.size();
  std::vector<uint64_t> bits((n + 63) / 64, 0);
  size_t k = 0;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  for (; k + 64 <= n; k += 64) {
    uint64_t word = 0;
    for (int q = 0; q < 4; ++q) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&v[k + 16 * q]));
      const uint32_t z = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(x, zero)));
      word |= static_cast<uint64_t>(~z & 0xFFFFu) << (16 * q);
    }
    bits[k >> 6] = word;
  }
#endif
  for (; k < n; ++k) {
    if (v[k]) bits[k >> 6] |= uint64_t{1} << (k & 63);
  }
  return bits;
}

// Calls f(k) for every nonzero byte of v, in order.
template <class F>
void ForEachNonZero(const std::vector<uint8_t>& v, F f) {
  const std::vector<uint64_t> bits = PackNonZero(v);
  for (size_t w = 0; w < bits.size(); ++w) {
    for (uint64_t x = bits[w]; x != 0; x &= x - 1) f(64 * w + std::countr_zero(x));
  }
}

// The thinned raster with neighbour queries (pinch-aware for grids).
class PixelSkeleton {
 public:
  PixelSkeleton(const Raster& r, std::vector<uint8_t> px)
      : r_(r), w_(r.width), h_(r.height), px_(std::move(px)) {}

  // Caches the adjacent-neighbour bits (ring order) of the given pixels;
  // Neighbours / Degree of them are then table look-ups.
  void CacheNeighbours(const std::vector<uint32_t>& pixels) {
    mask_.assign(px_.size(), 0);
    for (int k = 0; k < 8; ++k) off_[k] = static_cast<int64_t>(kDj[k]) * w_ + kDi[k];
    // `pixels` ascend (raster order), so the row is tracked without division;
    // any order stays correct, only slower.
    uint32_t j = 0, row = 0;
    for (uint32_t c : pixels) {
      if (c < row || c - row >= static_cast<uint32_t>(w_)) {
        j = c / static_cast<uint32_t>(w_);
        row = j * static_cast<uint32_t>(w_);
      }
      const int i = static_cast<int>(c - row);
      uint8_t m = 0;
      for (int k = 0; k < 8; ++k) {
        const int ii = i + kDi[k], jj = static_cast<int>(j) + kDj[k];
        if (ii < 0 || jj < 0 || ii >= w_ || jj >= h_) continue;
        const uint32_t q = static_cast<uint32_t>(static_cast<int64_t>(c) + off_[k]);
        if (!(px_[q] & kSk)) continue;
        if (r_.diagonal_pinch_blocked && kDi[k] != 0 && kDj[k] != 0 &&
            !r_.free[static_cast<size_t>(c) + kDi[k]] &&
            !r_.free[static_cast<size_t>(static_cast<int64_t>(c) + kDj[k] * int64_t{w_})]) {
          continue;
        }
        m |= static_cast<uint8_t>(1u << k);
      }
      mask_[c] = m;
    }
    cached_ = true;
  }
  // Adjacent skeleton pixels of c in ring order (N, NE, E, ..., NW).
  int Neighbours(uint32_t c, uint32_t out[8]) const {
    if (!cached_) return NeighboursSlow(c, out);
    int n = 0;
    for (unsigned m = mask_[c]; m != 0; m &= m - 1) {
      out[n++] = static_cast<uint32_t>(c + off_[std::countr_zero(m)]);
    }
    return n;
  }
  int NeighboursSlow(uint32_t c, uint32_t out[8]) const {
    const int i = static_cast<int>(c % static_cast<uint32_t>(w_));
    const int j = static_cast<int>(c / static_cast<uint32_t>(w_));
    int n = 0;
    for (int k = 0; k < 8; ++k) {
      const int ii = i + kDi[k], jj = j + kDj[k];
      if (ii < 0 || jj < 0 || ii >= w_ || jj >= h_) continue;
      const uint32_t q = static_cast<uint32_t>(jj) * w_ + ii;
      if (!(px_[q] & kSk)) continue;
      if (r_.diagonal_pinch_blocked && kDi[k] != 0 && kDj[k] != 0 &&
          !r_.free[static_cast<size_t>(j) * w_ + ii] &&
          !r_.free[static_cast<size_t>(jj) * w_ + i]) {
        continue;
      }
      out[n++] = q;
    }
    return n;
  }
  int Degree(uint32_t c) const {
    if (cached_) return std::popcount(static_cast<unsigned>(mask_[c]));
    uint32_t nb[8];
    return Neighbours(c, nb);
  }
  uint8_t& operator[](uint32_t c) { return px_[c]; }
  uint8_t operator[](uint32_t c) const { return px_[c]; }
  Vec2 Center(uint32_t c) const {
    return r_.CellCenter(static_cast<int>(c % static_cast<uint32_t>(w_)),
                         static_cast<int>(c / static_cast<uint32_t>(w_)));
  }
  double Step(uint32_t a, uint32_t b) const {
    const bool diag = (a % w_ != b % w_) && (a / w_ != b / w_);
    return diag ? r_.resolution * M_SQRT2 : r_.resolution;
  }
  size_t size() const { return px_.size(); }

 private:
  const Raster& r_;
  int w_, h_;
  std::vector<uint8_t> px_;
  std::vector<uint8_t> mask_;
  int64_t off_[8] = {};
  bool cached_ = false;
};

struct BuildArc {
  uint32_t from = 0, to = 0;
  std::vector<uint32_t> chain;  // Cells, from's pixel ... to's pixel.
  double length = 0;            // Along the chain.
  bool alive = true;
};

struct PixelGraph {
  std::vector<uint32_t> vertex_cell;
  std::vector<BuildArc> arcs;
};

// Traces vertices and arcs in the thinned raster.
PixelGraph Trace(PixelSkeleton& sk, const std::vector<uint32_t>& skeleton) {
  PixelGraph g;
  absl::flat_hash_map<uint32_t, uint32_t> vid;     // Node pixel -> vertex.
  absl::flat_hash_map<uint32_t, uint32_t> toward;  // Node pixel -> next pixel to its vertex's.
  std::vector<uint32_t> nodes;
  sk.CacheNeighbours(skeleton);
  for (uint32_t c : skeleton) {
    if (sk.Degree(c) != 2) {
      sk[c] |= kNode;
      nodes.push_back(c);
    }
  }
  // Vertices: each cluster of touching junction pixels is one, at the pixel
  // nearest the cluster's centroid; other node pixels are their own.
  uint32_t nb[8], nb2[8];
  std::vector<uint32_t> cluster, queue;
  for (uint32_t c : nodes) {
    if (vid.contains(c)) continue;
    const uint32_t v = static_cast<uint32_t>(g.vertex_cell.size());
    if (sk.Degree(c) < 3) {
      vid[c] = v;
      toward[c] = c;
      g.vertex_cell.push_back(c);
      continue;
    }
    cluster.assign(1, c);
    vid[c] = v;
    for (size_t h = 0; h < cluster.size(); ++h) {
      const int n = sk.Neighbours(cluster[h], nb);
      for (int k = 0; k < n; ++k) {
        const uint32_t q = nb[k];
        if ((sk[q] & kNode) && !vid.contains(q) && sk.Degree(q) >= 3) {
          vid[q] = v;
          cluster.push_back(q);
        }
      }
    }
    Vec2 centroid(0, 0);
    for (uint32_t q : cluster) centroid += sk.Center(q);
    centroid /= static_cast<double>(cluster.size());
    uint32_t rep = cluster[0];
    double best = kInf;
    for (uint32_t q : cluster) {
      const double d = (sk.Center(q) - centroid).squaredNorm();
      if (d < best) {
        best = d;
        rep = q;
      }
    }
    // Paths inside the cluster to the representative pixel.
    queue.assign(1, rep);
    toward[rep] = rep;
    for (size_t h = 0; h < queue.size(); ++h) {
      const int n = sk.Neighbours(queue[h], nb);
      for (int k = 0; k < n; ++k) {
        const uint32_t q = nb[k];
        auto it = vid.find(q);
        if (it != vid.end() && it->second == v && !toward.contains(q)) {
          toward[q] = queue[h];
          queue.push_back(q);
        }
      }
    }
    g.vertex_cell.push_back(rep);
  }
  auto append_to_vertex = [&](uint32_t c, std::vector<uint32_t>* chain) {
    while (toward[c] != c) {
      c = toward[c];
      chain->push_back(c);
    }
  };
  auto start_chain = [&](uint32_t c, std::vector<uint32_t>* chain) {
    chain->clear();
    append_to_vertex(c, chain);
    std::reverse(chain->begin(), chain->end());
    chain->push_back(c);
  };
  auto finish = [&](BuildArc* arc) {
    arc->length = 0;
    for (size_t k = 1; k < arc->chain.size(); ++k) {
      arc->length += sk.Step(arc->chain[k - 1], arc->chain[k]);
    }
  };
  // Arcs: walk from every node pixel along each unvisited chain.
  for (uint32_t c : nodes) {
    const uint32_t v = vid[c];
    const int n = sk.Neighbours(c, nb);
    for (int k = 0; k < n; ++k) {
      const uint32_t q = nb[k];
      if (sk[q] & kNode) {
        const uint32_t w = vid[q];
        if (w == v) continue;  // Same cluster.
        // Two node pixels of different vertices touch only when one is an
        // end point (a junction next to a junction is the same cluster).
        const bool c_end = n == 1, q_end = sk.Degree(q) == 1;
        if (!(c_end && (!q_end || c < q))) continue;
        BuildArc arc;
        arc.from = v;
        arc.to = w;
        start_chain(c, &arc.chain);
        arc.chain.push_back(q);
        append_to_vertex(q, &arc.chain);
        finish(&arc);
        g.arcs.push_back(std::move(arc));
        continue;
      }
      if (sk[q] & kVisited) continue;
      BuildArc arc;
      arc.from = v;
      start_chain(c, &arc.chain);
      uint32_t prev = c, cur = q;
      while (true) {
        arc.chain.push_back(cur);
        if (sk[cur] & kNode) {
          arc.to = vid[cur];
          append_to_vertex(cur, &arc.chain);
          break;
        }
        sk[cur] |= kVisited;
        sk.Neighbours(cur, nb2);  // Exactly two.
        const uint32_t next = nb2[0] == prev ? nb2[1] : nb2[0];
        prev = cur;
        cur = next;
      }
      finish(&arc);
      g.arcs.push_back(std::move(arc));
    }
  }
  // Cycles without a junction: a vertex on one pixel, one arc around.
  for (uint32_t c : skeleton) {
    if (sk[c] & (kNode | kVisited)) continue;
    const uint32_t v = static_cast<uint32_t>(g.vertex_cell.size());
    g.vertex_cell.push_back(c);
    sk[c] |= kNode;
    BuildArc arc;
    arc.from = arc.to = v;
    arc.chain.push_back(c);
    sk.Neighbours(c, nb2);
    uint32_t prev = c, cur = nb2[0];
    while (true) {
      arc.chain.push_back(cur);
      if (cur == c) break;
      sk[cur] |= kVisited;
      sk.Neighbours(cur, nb2);
      const uint32_t next = nb2[0] == prev ? nb2[1] : nb2[0];
      prev = cur;
      cur = next;
    }
    finish(&arc);
    g.arcs.push_back(std::move(arc));
  }
  return g;
}

// Prunes spurs shorter than `min_spur` (an end point's arc whose other end is
// a junction), merging vertices left with two arc ends, until stable.
uint64_t PruneSpurs(PixelGraph* g, double min_spur, std::vector<uint8_t>* vertex_alive) {
  const size_t nv = g->vertex_cell.size();
  std::vector<std::vector<uint32_t>> inc(nv);  // Arc ends per vertex.
  std::vector<int> degree(nv, 0);
  for (uint32_t a = 0; a < g->arcs.size(); ++a) {
    inc[g->arcs[a].from].push_back(a);
    inc[g->arcs[a].to].push_back(a);
    ++degree[g->arcs[a].from];
    ++degree[g->arcs[a].to];
  }
  vertex_alive->assign(nv, 1);
  auto merge = [&](uint32_t v) {
    // v has two arc ends on two different arcs: join them through v.
    uint32_t a = UINT32_MAX, b = UINT32_MAX;
    for (uint32_t e : inc[v]) {
      if (!g->arcs[e].alive) continue;
      if (a == UINT32_MAX) {
        a = e;
      } else if (e != a) {
        b = e;
      }
    }
    if (a == UINT32_MAX || b == UINT32_MAX) return false;  // A cycle through v.
    BuildArc& A = g->arcs[a];
    BuildArc& B = g->arcs[b];
    if (A.to != v) {
      std::reverse(A.chain.begin(), A.chain.end());
      std::swap(A.from, A.to);
    }
    if (B.from != v) {
      std::reverse(B.chain.begin(), B.chain.end());
      std::swap(B.from, B.to);
    }
    A.chain.insert(A.chain.end(), B.chain.begin() + 1, B.chain.end());
    A.to = B.to;
    A.length += B.length;
    B.alive = false;
    B.chain = {};
    for (uint32_t& e : inc[B.to]) {
      if (e == b) e = a;
    }
    inc[v].clear();
    degree[v] = 0;
    (*vertex_alive)[v] = 0;
    return true;
  };
  auto merge_all = [&] {
    for (uint32_t v = 0; v < nv; ++v) {
      if ((*vertex_alive)[v] && degree[v] == 2) merge(v);
    }
  };
  uint64_t pruned = 0;
  std::vector<uint32_t> cands;
  while (true) {
    merge_all();
    cands.clear();
    for (uint32_t a = 0; a < g->arcs.size(); ++a) {
      const BuildArc& arc = g->arcs[a];
      if (!arc.alive || arc.from == arc.to || arc.length >= min_spur) continue;
      const int df = degree[arc.from], dt = degree[arc.to];
      if ((df == 1 && dt >= 3) || (dt == 1 && df >= 3)) cands.push_back(a);
    }
    if (cands.empty()) break;
    std::stable_sort(cands.begin(), cands.end(),
                     [&](uint32_t x, uint32_t y) { return g->arcs[x].length < g->arcs[y].length; });
    bool any = false;
    for (uint32_t a : cands) {
      BuildArc& arc = g->arcs[a];
      const bool from_end = degree[arc.from] == 1;
      const uint32_t end = from_end ? arc.from : arc.to;
      const uint32_t junction = from_end ? arc.to : arc.from;
      if (degree[end] != 1 || degree[junction] < 3) continue;
      arc.alive = false;
      arc.chain = {};
      degree[end] = 0;
      --degree[junction];
      (*vertex_alive)[end] = 0;
      ++pruned;
      any = true;
    }
    if (!any) break;
  }
  return pruned;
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
};

absl::StatusOr<SkeletonGraph> SkeletonGraph::Build(const Raster& free_raster,
                                                   const CollisionChecker& checker,
                                                   const SkeletonOptions& options,
                                                   const StopCondition& stop) {
  const Raster& r = free_raster;
  if (r.width <= 0 || r.height <= 0 ||
      r.free.size() != static_cast<size_t>(r.width) * static_cast<size_t>(r.height)) {
    return absl::InvalidArgumentError(absl::StrCat("skeleton: raster of ", r.width, " x ", r.height,
                                                   " with ", r.free.size(),
                                                   " cells is inconsistent"));
  }
  if (static_cast<int64_t>(r.width) * r.height > kMaxGridCells) {
    return absl::ResourceExhaustedError("skeleton: raster too large");
  }
  if (!(r.resolution > 0) || !std::isfinite(r.resolution) || !IsFinite(r.origin)) {
    return absl::InvalidArgumentError("skeleton: raster resolution/origin must be finite, > 0");
  }
  if (!std::isfinite(options.min_spur_length) || !std::isfinite(options.simplify_tolerance)) {
    return absl::InvalidArgumentError("skeleton: options must be finite");
  }
  if (options.attach_candidates < 1 || options.attach_candidates > 64) {
    return absl::InvalidArgumentError("skeleton: attach_candidates must be in 1..64");
  }
  SkeletonGraph sg;
  sg.raster_width_ = r.width;
  sg.raster_height_ = r.height;
  sg.resolution_ = r.resolution;
  sg.origin_ = r.origin;
  sg.simplify_tolerance_ =
      options.simplify_tolerance < 0 ? r.resolution : options.simplify_tolerance;
  sg.attach_candidates_ = options.attach_candidates;
  const double min_spur = options.min_spur_length < 0 ? 3 * r.resolution : options.min_spur_length;
  SkeletonBuildStats& st = sg.stats_;
  st.raster_width = r.width;
  st.raster_height = r.height;

  // 1. Thinning.
  const absl::Time t0 = absl::Now();
  std::vector<uint8_t> px = r.free;
  ThinningOptions topt;
  topt.diagonal_pinch_blocked = r.diagonal_pinch_blocked;
  ThinningStats tstats;
  if (!ThinZhangSuen(&px, r.width, r.height, topt, &tstats, stop)) {
    return StopStatus(stop, "skeleton thinning");
  }
  st.thinning_iterations = tstats.iterations;
  const absl::Time t1 = absl::Now();
  st.thinning_ms = absl::ToDoubleMilliseconds(t1 - t0);

  // 2. Vertices and arcs of the pixel skeleton, spurs pruned.
  std::vector<uint32_t> skeleton;
  ForEachNonZero(px, [&](size_t c) { skeleton.push_back(static_cast<uint32_t>(c)); });
  st.skeleton_pixels = skeleton.size();
  PixelSkeleton sk(r, std::move(px));
  PixelGraph pg = Trace(sk, skeleton);
  if (stop.ShouldStop()) return StopStatus(stop, "skeleton graph");
  std::vector<uint8_t> vertex_alive;
  st.spurs_pruned = PruneSpurs(&pg, min_spur, &vertex_alive);

  // 3. Compact numbering, polylines, adjacency.
  std::vector<uint32_t> new_id(pg.vertex_cell.size(), UINT32_MAX);
  for (uint32_t v = 0; v < pg.vertex_cell.size(); ++v) {
    if (!vertex_alive[v]) continue;
    new_id[v] = static_cast<uint32_t>(sg.vertices_.size());
    sg.vertices_.push_back(sk.Center(pg.vertex_cell[v]));
  }
  std::vector<uint8_t> has_arc(sg.vertices_.size(), 0);
  sg.chain_start_.push_back(0);
  sg.poly_start_.push_back(0);
  std::vector<uint32_t> keep;
  uint64_t checks = 0;
  for (BuildArc& a : pg.arcs) {
    if (!a.alive) continue;
    if ((sg.arcs_.size() & 63) == 63 && stop.ShouldStop()) {
      return StopStatus(stop, "skeleton graph");
    }
    Arc arc;
    arc.from = new_id[a.from];
    arc.to = new_id[a.to];
    has_arc[arc.from] = has_arc[arc.to] = 1;
    const uint32_t n = static_cast<uint32_t>(a.chain.size());
    keep.assign(1, 0);
    SimplifyChain([&](uint32_t k) { return sk.Center(a.chain[k]); }, n, sg.simplify_tolerance_,
                  checker, &keep, &checks);
    double cum = 0;
    for (size_t k = 0; k < keep.size(); ++k) {
      const Vec2 p = sk.Center(a.chain[keep[k]]);
      if (k > 0) cum += (p - arc.polyline.back()).norm();
      arc.polyline.push_back(p);
      sg.poly_pos_.push_back(keep[k]);
      sg.poly_cum_.push_back(cum);
    }
    arc.length = cum;
    sg.poly_start_.push_back(static_cast<uint32_t>(sg.poly_pos_.size()));
    sg.chain_cells_.insert(sg.chain_cells_.end(), a.chain.begin(), a.chain.end());
    sg.chain_start_.push_back(static_cast<uint32_t>(sg.chain_cells_.size()));
    st.polyline_points += arc.polyline.size();
    sg.arcs_.push_back(std::move(arc));
    a.chain = {};
  }
  st.collision_checks = checks;
  const size_t nv = sg.vertices_.size();
  sg.adj_start_.assign(nv + 1, 0);
  for (const Arc& a : sg.arcs_) {
    ++sg.adj_start_[a.from + 1];
    if (a.to != a.from) ++sg.adj_start_[a.to + 1];
  }
  for (size_t v = 0; v < nv; ++v) sg.adj_start_[v + 1] += sg.adj_start_[v];
  sg.adj_.resize(sg.adj_start_[nv]);
  {
    std::vector<uint32_t> fill(sg.adj_start_.begin(), sg.adj_start_.end() - 1);
    for (uint32_t a = 0; a < sg.arcs_.size(); ++a) {
      const Arc& arc = sg.arcs_[a];
      sg.adj_[fill[arc.from]++] = AdjEntry{arc.length, arc.to, a};
      if (arc.to != arc.from) sg.adj_[fill[arc.to]++] = AdjEntry{arc.length, arc.from, a};
    }
  }

  // 4. Spatial index: each kept skeleton pixel once, bucketed by block.
  sg.blocks_x_ = (r.width + kBlock - 1) / kBlock;
  sg.blocks_y_ = (r.height + kBlock - 1) / kBlock;
  const size_t nblocks = static_cast<size_t>(sg.blocks_x_) * sg.blocks_y_;
  std::vector<std::pair<uint32_t, IndexEntry>> items;  // (block, entry).
  const uint32_t W = static_cast<uint32_t>(r.width);
  auto block_of = [&](uint32_t cell) {
    const uint32_t i = cell % static_cast<uint32_t>(r.width);
    const uint32_t j = cell / static_cast<uint32_t>(r.width);
    return (j / kBlock) * static_cast<uint32_t>(sg.blocks_x_) + i / kBlock;
  };
  for (uint32_t a = 0; a < sg.arcs_.size(); ++a) {
    for (uint32_t k = sg.chain_start_[a]; k < sg.chain_start_[a + 1]; ++k) {
      const uint32_t c = sg.chain_cells_[k];
      if (sk[c] & kIndexed) continue;
      sk[c] |= kIndexed;
      items.push_back({block_of(c), IndexEntry{a, k - sg.chain_start_[a], c % W, c / W}});
    }
  }
  for (uint32_t v = 0; v < pg.vertex_cell.size(); ++v) {
    if (!vertex_alive[v] || has_arc[new_id[v]]) continue;
    const uint32_t c = pg.vertex_cell[v];
    sk[c] |= kIndexed;
    items.push_back({block_of(c), IndexEntry{kLoneVertex | new_id[v], 0, c % W, c / W}});
  }
  sg.block_start_.assign(nblocks + 1, 0);
  for (const auto& it : items) ++sg.block_start_[it.first + 1];
  for (size_t b = 0; b < nblocks; ++b) sg.block_start_[b + 1] += sg.block_start_[b];
  sg.entries_.resize(items.size());
  {
    std::vector<uint32_t> fill(sg.block_start_.begin(), sg.block_start_.end() - 1);
    for (const auto& it : items) sg.entries_[fill[it.first]++] = it.second;
  }
  const size_t words = (r.free.size() + 63) / 64;
  sg.free_bits_ = PackNonZero(r.free);
  sg.skeleton_bits_.assign(words, 0);
  for (const IndexEntry& e : sg.entries_) {
    const size_t c = static_cast<size_t>(e.j) * r.width + e.i;
    sg.skeleton_bits_[c >> 6] |= uint64_t{1} << (c & 63);
  }
  sg.diagonal_pinch_blocked_ = r.diagonal_pinch_blocked;
  st.graph_ms = absl::ToDoubleMilliseconds(absl::Now() - t1);
  return sg;
}

size_t SkeletonGraph::BytesHeld() const {
  size_t bytes = sizeof(*this) + vertices_.capacity() * sizeof(Vec2) +
                 arcs_.capacity() * sizeof(Arc) + adj_start_.capacity() * 4 +
                 adj_.capacity() * sizeof(AdjEntry) + chain_start_.capacity() * 4 +
                 chain_cells_.capacity() * 4 + poly_start_.capacity() * 4 +
                 poly_pos_.capacity() * 4 + poly_cum_.capacity() * sizeof(double) +
                 block_start_.capacity() * 4 + entries_.capacity() * sizeof(IndexEntry) +
                 (free_bits_.capacity() + skeleton_bits_.capacity()) * sizeof(uint64_t);
  for (const Arc& a : arcs_) bytes += a.polyline.capacity() * sizeof(Vec2);
  return bytes;
}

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
    if (ring <= max_ring) {
      if (ring == 0) {
        add_block(bi, bj);
      } else {
        for (int x = bi - ring; x <= bi + ring; ++x) {
          add_block(x, bj - ring);
          add_block(x, bj + ring);
        }
        for (int y = bj - ring + 1; y <= bj + ring - 1; ++y) {
          add_block(bi - ring, y);
          add_block(bi + ring, y);
        }
      }
    }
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
  Attachment att;
  att.ref = entry->ref;
  att.pos = entry->pos;
  att.point = pts.back();
  att.via_begin = static_cast<uint32_t>(via->size());
  Vec2 prev = p;
  for (uint32_t k : keep) {
    att.dist += (pts[k] - prev).norm();
    prev = pts[k];
    if (k + 1 < pts.size()) via->push_back(pts[k]);
  }
  att.via_end = static_cast<uint32_t>(via->size());
  out->push_back(att);
  return true;
}

PlanOutcome SkeletonGraph::Search(const Vec2& start, const Vec2& goal, const StopCondition& stop,
                                  QueryScratch* scp, uint64_t* expanded) const {
  QueryScratch& sc = *scp;
  const uint32_t nv = static_cast<uint32_t>(vertices_.size());
  const uint32_t S = nv, G = nv + 1;
  sc.Prepare(nv + 2);
  const uint32_t gen = sc.gen;

  // Virtual edges of the split arcs.
  using VE = VirtualEdge;
  sc.start_edges.clear();
  sc.goal_edges.clear();
  for (uint32_t i = 0; i < sc.start_att.size(); ++i) {
    const Attachment& a = sc.start_att[i];
    if (a.ref & kLoneVertex) {
      sc.start_edges.push_back(VE{a.ref & ~kLoneVertex, a.dist, i, 0, VE::kLone});
      continue;
    }
    const uint32_t n = ChainSize(a.ref);
    const bool loop = arcs_[a.ref].from == arcs_[a.ref].to;
    if (a.pos < n - 1 || loop) {
      sc.start_edges.push_back(
          VE{arcs_[a.ref].from, a.dist + PieceLength(a.ref, a.pos, 0), i, 0, VE::kTowardFrom});
    }
    if (a.pos > 0) {
      sc.start_edges.push_back(
          VE{arcs_[a.ref].to, a.dist + PieceLength(a.ref, a.pos, n - 1), i, 0, VE::kTowardTo});
    }
  }
  for (uint32_t i = 0; i < sc.goal_att.size(); ++i) {
    const Attachment& a = sc.goal_att[i];
    if (a.ref & kLoneVertex) {
      const uint32_t v = a.ref & ~kLoneVertex;
      sc.goal_edges.push_back(VE{v, a.dist, i, 0, VE::kLone});
      sc.nodes[v].goal_mark = gen;
    } else {
      const uint32_t n = ChainSize(a.ref);
      const bool loop = arcs_[a.ref].from == arcs_[a.ref].to;
      if (a.pos < n - 1 || loop) {
        const uint32_t v = arcs_[a.ref].from;
        sc.goal_edges.push_back(
            VE{v, a.dist + PieceLength(a.ref, 0, a.pos), i, 0, VE::kTowardFrom});
        sc.nodes[v].goal_mark = gen;
      }
      if (a.pos > 0) {
        const uint32_t v = arcs_[a.ref].to;
        sc.goal_edges.push_back(
            VE{v, a.dist + PieceLength(a.ref, n - 1, a.pos), i, 0, VE::kTowardTo});
        sc.nodes[v].goal_mark = gen;
      }
    }
    // Start and goal on the same arc (or lone vertex): along it directly.
    for (uint32_t j = 0; j < sc.start_att.size(); ++j) {
      const Attachment& s = sc.start_att[j];
      if (s.ref != a.ref) continue;
      const double along = (a.ref & kLoneVertex) ? 0 : PieceLength(a.ref, s.pos, a.pos);
      sc.start_edges.push_back(VE{G, s.dist + along + a.dist, j, i, VE::kDirect});
    }
  }

  // A* with the Euclidean heuristic (consistent: every edge costs at least
  // the straight distance between its ends).
  auto h = [&](uint32_t v) {
    return v < nv ? (vertices_[v] - goal).norm() : (v == G ? 0.0 : (start - goal).norm());
  };
  auto& heap = sc.heap;
  heap.clear();
  auto relax = [&](uint32_t v, double d, uint32_t from, int32_t edge) {
    QueryScratch::Node& x = sc.nodes[v];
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
    if (sc.nodes[u].closed == gen) continue;
    sc.nodes[u].closed = gen;
    if ((++*expanded & 255) == 0 && stop.ShouldStop()) {
      return stop.Check() == StopReason::kCancelled ? PlanOutcome::kCancelled
                                                    : PlanOutcome::kDeadlineExceeded;
    }
    if (u == G) {
      sc.route.clear();
      for (uint32_t v = G; v != S; v = sc.nodes[v].parent) {
        sc.route.push_back({v, sc.nodes[v].edge});
      }
      std::reverse(sc.route.begin(), sc.route.end());
      return PlanOutcome::kOk;
    }
    const double gu = sc.nodes[u].g;
    if (u == S) {
      for (uint32_t e = 0; e < sc.start_edges.size(); ++e) {
        const VE& ve = sc.start_edges[e];
        relax(ve.kind == VE::kDirect ? G : ve.vertex, ve.cost, S, -1 - static_cast<int32_t>(e));
      }
      continue;
    }
    for (uint32_t k = adj_start_[u]; k < adj_start_[u + 1]; ++k) {
      const AdjEntry& e = adj_[k];
      relax(e.other, gu + e.length, u, static_cast<int32_t>(e.arc));
    }
    if (sc.nodes[u].goal_mark == gen) {
      for (uint32_t e = 0; e < sc.goal_edges.size(); ++e) {
        const VE& ve = sc.goal_edges[e];
        if (ve.vertex == u) relax(G, gu + ve.cost, u, -1 - static_cast<int32_t>(e));
      }
    }
  }
  return PlanOutcome::kNoPath;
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
  const PlanOutcome stopped = stop.Check() == StopReason::kCancelled
                                  ? PlanOutcome::kCancelled
                                  : PlanOutcome::kDeadlineExceeded;
  PlanOutcome outcome = PlanOutcome::kNoPath;
  // Attachments of p: visible skeleton pixels; when none is found within
  // kMaxMisses blocked candidates, the raster walk; when that fails too, the
  // visible search without the cap.
  constexpr int kMaxMisses = 256;
  auto attach = [&](const Vec2& p, std::vector<Attachment>* att, std::vector<Vec2>* via,
                    bool* walked) {
    bool capped = false;
    if (!FindAttachments(p, checker, stop, kMaxMisses, att, &checks, &capped)) return false;
    if (!att->empty()) return true;
    *walked = true;
    if (!WalkToSkeleton(p, checker, stop, att, via, &checks)) return false;
    if (!att->empty() || !capped) return true;
    return FindAttachments(p, checker, stop, -1, att, &checks, &capped);
  };
  [&] {
    sc.start_via.clear();
    sc.goal_via.clear();
    bool walked_start = false, walked_goal = false;
    if (!attach(start, &sc.start_att, &sc.start_via, &walked_start) ||
        !attach(goal, &sc.goal_att, &sc.goal_via, &walked_goal)) {
      outcome = stopped;
      return;
    }
    if (sc.start_att.empty() || sc.goal_att.empty()) return;  // kNoPath.
    outcome = Search(start, goal, stop, &sc, &expanded);
    if (outcome != PlanOutcome::kNoPath || (walked_start && walked_goal)) return;
    // The visible pixels may all lie in other raster components (seen through
    // gaps finer than a cell): walk the raster too and search again.
    if (!walked_start &&
        !WalkToSkeleton(start, checker, stop, &sc.start_att, &sc.start_via, &checks)) {
      outcome = stopped;
      return;
    }
    if (!walked_goal && !WalkToSkeleton(goal, checker, stop, &sc.goal_att, &sc.goal_via, &checks)) {
      outcome = stopped;
      return;
    }
    outcome = Search(start, goal, stop, &sc, &expanded);
  }();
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
  using VE = VirtualEdge;
  Polyline& out = *path;
  out.push_back(start);
  auto start_prefix = [&](const Attachment& a) {
    out.insert(out.end(), sc.start_via.begin() + a.via_begin, sc.start_via.begin() + a.via_end);
    out.push_back(a.point);
  };
  auto goal_suffix = [&](const Attachment& a) {
    out.push_back(a.point);
    for (uint32_t k = a.via_end; k > a.via_begin; --k) out.push_back(sc.goal_via[k - 1]);
  };
  const uint32_t S = static_cast<uint32_t>(vertices_.size()), G = S + 1;
  uint32_t at = S;
  for (const auto& [v, edge] : sc.route) {
    if (at == S) {
      const VE& ve = sc.start_edges[-1 - edge];
      const Attachment& a = sc.start_att[ve.att];
      start_prefix(a);
      if (ve.kind == VE::kTowardFrom) {
        AppendPiece(a.ref, a.pos, 0, checker, &out, &checks);
      } else if (ve.kind == VE::kTowardTo) {
        AppendPiece(a.ref, a.pos, ChainSize(a.ref) - 1, checker, &out, &checks);
      } else if (ve.kind == VE::kDirect) {
        const Attachment& b = sc.goal_att[ve.att_goal];
        if (!(a.ref & kLoneVertex)) AppendPiece(a.ref, a.pos, b.pos, checker, &out, &checks);
        goal_suffix(b);
      }
    } else if (v == G) {
      const VE& ve = sc.goal_edges[-1 - edge];
      const Attachment& a = sc.goal_att[ve.att];
      if (ve.kind == VE::kTowardFrom) {
        AppendPiece(a.ref, 0, a.pos, checker, &out, &checks);
      } else if (ve.kind == VE::kTowardTo) {
        AppendPiece(a.ref, ChainSize(a.ref) - 1, a.pos, checker, &out, &checks);
      }
      goal_suffix(a);
    } else {
      const Arc& arc = arcs_[edge];
      if (arc.from == at) {
        out.insert(out.end(), arc.polyline.begin() + 1, arc.polyline.end());
      } else {
        out.insert(out.end(), arc.polyline.rbegin() + 1, arc.polyline.rend());
      }
    }
    at = v;
  }
  out.push_back(goal);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.size() == 1) out.push_back(goal);
  ctr->collision_checks += checks;
  return PlanOutcome::kOk;
}

}  // namespace dpnav
