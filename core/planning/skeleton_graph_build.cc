// SkeletonGraph::Build: the thinned raster traced into vertices and arcs
// (Trace), spurs pruned, arcs simplified, the spatial index and the bit
// rasters the queries use. The queries are in skeleton_graph.cc.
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
#include "core/planning/internal/skeleton_shared.h"
#include "core/planning/skeleton_graph.h"
#include "core/planning/thinning.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dpnav {
namespace {

using planning_internal::kBlock;
using planning_internal::kDi;
using planning_internal::kDj;
using planning_internal::kInf;
using planning_internal::SimplifyChain;

// Per-pixel flags while the graph is extracted.
constexpr uint8_t kSk = 1;       // Skeleton pixel.
constexpr uint8_t kNode = 2;     // Degree != 2 (or the vertex put on a cycle).
constexpr uint8_t kVisited = 4;  // Chain pixel already on an arc.
constexpr uint8_t kIndexed = 8;  // Already in the spatial index.

absl::Status StopStatus(const StopCondition& stop, absl::string_view what) {
  if (stop.Check() == StopReason::kCancelled) {
    return absl::CancelledError(absl::StrCat(what, " cancelled"));
  }
  return absl::DeadlineExceededError(absl::StrCat(what, ": deadline exceeded"));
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

}  // namespace dpnav
