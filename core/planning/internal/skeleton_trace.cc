#include "core/planning/internal/skeleton_trace.h"

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dpnav::planning_internal {

// 16 bytes at a time where SSE2 is, the rest one byte at a time.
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

namespace {

// Traces vertices and arcs in the thinned raster: pixels of degree != 2 are
// node pixels; each cluster of touching junction pixels becomes one vertex,
// every other node pixel its own; arcs are the chains between them, and a
// cycle without a junction gets a vertex of its own.
class Tracer {
 public:
  Tracer(PixelSkeleton& sk, const std::vector<uint32_t>& skeleton) : sk_(sk), skeleton_(skeleton) {}

  PixelGraph Run() {
    sk_.CacheNeighbours(skeleton_);
    for (uint32_t c : skeleton_) {
      if (sk_.Degree(c) != 2) {
        sk_[c] |= kNode;
        nodes_.push_back(c);
      }
    }
    for (uint32_t c : nodes_) {
      if (vid_.contains(c)) continue;
      AddVertex(c);
    }
    // Arcs: walk from every node pixel along each unvisited chain.
    for (uint32_t c : nodes_) TraceArcsFrom(c);
    for (uint32_t c : skeleton_) {
      if (sk_[c] & (kNode | kVisited)) continue;
      TraceCycle(c);
    }
    return std::move(g_);
  }

 private:
  // The vertex of node pixel c: c itself when it is an end point, otherwise
  // its cluster of touching junction pixels, at the pixel nearest the
  // cluster's centroid, with paths inside the cluster to that pixel.
  void AddVertex(uint32_t c) {
    const uint32_t v = static_cast<uint32_t>(g_.vertex_cell.size());
    if (sk_.Degree(c) < 3) {
      vid_[c] = v;
      toward_[c] = c;
      g_.vertex_cell.push_back(c);
      return;
    }
    cluster_.assign(1, c);
    vid_[c] = v;
    for (size_t h = 0; h < cluster_.size(); ++h) {
      const int n = sk_.Neighbours(cluster_[h], nb_);
      for (int k = 0; k < n; ++k) {
        const uint32_t q = nb_[k];
        if ((sk_[q] & kNode) && !vid_.contains(q) && sk_.Degree(q) >= 3) {
          vid_[q] = v;
          cluster_.push_back(q);
        }
      }
    }
    const uint32_t rep = NearestToCentroid(cluster_);
    // Paths inside the cluster to the representative pixel.
    queue_.assign(1, rep);
    toward_[rep] = rep;
    for (size_t h = 0; h < queue_.size(); ++h) {
      const int n = sk_.Neighbours(queue_[h], nb_);
      for (int k = 0; k < n; ++k) {
        const uint32_t q = nb_[k];
        auto it = vid_.find(q);
        if (it != vid_.end() && it->second == v && !toward_.contains(q)) {
          toward_[q] = queue_[h];
          queue_.push_back(q);
        }
      }
    }
    g_.vertex_cell.push_back(rep);
  }

  uint32_t NearestToCentroid(const std::vector<uint32_t>& cluster) const {
    Vec2 centroid(0, 0);
    for (uint32_t q : cluster) centroid += sk_.Center(q);
    centroid /= static_cast<double>(cluster.size());
    uint32_t rep = cluster[0];
    double best = kInf;
    for (uint32_t q : cluster) {
      const double d = (sk_.Center(q) - centroid).squaredNorm();
      if (d < best) {
        best = d;
        rep = q;
      }
    }
    return rep;
  }

  // The arcs leaving node pixel c that are not traced yet.
  void TraceArcsFrom(uint32_t c) {
    const uint32_t v = vid_[c];
    uint32_t nb[8];
    const int n = sk_.Neighbours(c, nb);
    for (int k = 0; k < n; ++k) {
      const uint32_t q = nb[k];
      if (sk_[q] & kNode) {
        const uint32_t w = vid_[q];
        if (w == v) continue;  // Same cluster.
        // Two node pixels of different vertices touch only when one is an
        // end point (a junction next to a junction is the same cluster).
        const bool c_end = n == 1, q_end = sk_.Degree(q) == 1;
        if (!(c_end && (!q_end || c < q))) continue;
        BuildArc arc;
        arc.from = v;
        arc.to = w;
        StartChain(c, &arc.chain);
        arc.chain.push_back(q);
        AppendToVertex(q, &arc.chain);
        Finish(std::move(arc));
        continue;
      }
      if (sk_[q] & kVisited) continue;
      BuildArc arc;
      arc.from = v;
      StartChain(c, &arc.chain);
      uint32_t prev = c, cur = q;
      while (true) {
        arc.chain.push_back(cur);
        if (sk_[cur] & kNode) {
          arc.to = vid_[cur];
          AppendToVertex(cur, &arc.chain);
          break;
        }
        sk_[cur] |= kVisited;
        const uint32_t next = NextAlongChain(prev, cur);
        prev = cur;
        cur = next;
      }
      Finish(std::move(arc));
    }
  }

  // A cycle without a junction through c: a vertex on c, one arc around.
  void TraceCycle(uint32_t c) {
    const uint32_t v = static_cast<uint32_t>(g_.vertex_cell.size());
    g_.vertex_cell.push_back(c);
    sk_[c] |= kNode;
    BuildArc arc;
    arc.from = arc.to = v;
    arc.chain.push_back(c);
    sk_.Neighbours(c, nb_);
    uint32_t prev = c, cur = nb_[0];
    while (true) {
      arc.chain.push_back(cur);
      if (cur == c) break;
      sk_[cur] |= kVisited;
      const uint32_t next = NextAlongChain(prev, cur);
      prev = cur;
      cur = next;
    }
    Finish(std::move(arc));
  }

  // The neighbour of chain pixel cur (exactly two) that is not prev.
  uint32_t NextAlongChain(uint32_t prev, uint32_t cur) {
    sk_.Neighbours(cur, nb_);
    return nb_[0] == prev ? nb_[1] : nb_[0];
  }

  void AppendToVertex(uint32_t c, std::vector<uint32_t>* chain) {
    while (toward_[c] != c) {
      c = toward_[c];
      chain->push_back(c);
    }
  }
  void StartChain(uint32_t c, std::vector<uint32_t>* chain) {
    chain->clear();
    AppendToVertex(c, chain);
    std::reverse(chain->begin(), chain->end());
    chain->push_back(c);
  }
  // Measures the arc along its chain and adds it.
  void Finish(BuildArc arc) {
    arc.length = 0;
    for (size_t k = 1; k < arc.chain.size(); ++k) {
      arc.length += sk_.Step(arc.chain[k - 1], arc.chain[k]);
    }
    g_.arcs.push_back(std::move(arc));
  }

  PixelSkeleton& sk_;
  const std::vector<uint32_t>& skeleton_;
  PixelGraph g_;
  absl::flat_hash_map<uint32_t, uint32_t> vid_;     // Node pixel -> vertex.
  absl::flat_hash_map<uint32_t, uint32_t> toward_;  // Node pixel -> next pixel to its vertex's.
  std::vector<uint32_t> nodes_;
  std::vector<uint32_t> cluster_, queue_;
  uint32_t nb_[8];
};

// Prunes spurs shorter than `min_spur` (an end point's arc whose other end is
// a junction), merging vertices left with two arc ends, until stable.
class SpurPruner {
 public:
  SpurPruner(PixelGraph* g, std::vector<uint8_t>* vertex_alive)
      : g_(*g), nv_(g->vertex_cell.size()), inc_(nv_), degree_(nv_, 0), alive_(*vertex_alive) {
    for (uint32_t a = 0; a < g_.arcs.size(); ++a) {
      inc_[g_.arcs[a].from].push_back(a);
      inc_[g_.arcs[a].to].push_back(a);
      ++degree_[g_.arcs[a].from];
      ++degree_[g_.arcs[a].to];
    }
    alive_.assign(nv_, 1);
  }

  uint64_t Run(double min_spur) {
    uint64_t pruned = 0;
    std::vector<uint32_t> cands;
    while (true) {
      for (uint32_t v = 0; v < nv_; ++v) {
        if (alive_[v] && degree_[v] == 2) MergeThrough(v);
      }
      Candidates(min_spur, &cands);
      if (cands.empty()) break;
      const uint64_t now = Prune(cands);
      if (now == 0) break;
      pruned += now;
    }
    return pruned;
  }

 private:
  // v has two arc ends on two different arcs: join them through v. False
  // for a cycle through v.
  bool MergeThrough(uint32_t v) {
    uint32_t a = UINT32_MAX, b = UINT32_MAX;
    for (uint32_t e : inc_[v]) {
      if (!g_.arcs[e].alive) continue;
      if (a == UINT32_MAX) {
        a = e;
      } else if (e != a) {
        b = e;
      }
    }
    if (a == UINT32_MAX || b == UINT32_MAX) return false;
    BuildArc& A = g_.arcs[a];
    BuildArc& B = g_.arcs[b];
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
    for (uint32_t& e : inc_[B.to]) {
      if (e == b) e = a;
    }
    inc_[v].clear();
    degree_[v] = 0;
    alive_[v] = 0;
    return true;
  }

  // The spurs shorter than min_spur, shortest first.
  void Candidates(double min_spur, std::vector<uint32_t>* cands) const {
    cands->clear();
    for (uint32_t a = 0; a < g_.arcs.size(); ++a) {
      const BuildArc& arc = g_.arcs[a];
      if (!arc.alive || arc.from == arc.to || arc.length >= min_spur) continue;
      const int df = degree_[arc.from], dt = degree_[arc.to];
      if ((df == 1 && dt >= 3) || (dt == 1 && df >= 3)) cands->push_back(a);
    }
    std::stable_sort(cands->begin(), cands->end(),
                     [&](uint32_t x, uint32_t y) { return g_.arcs[x].length < g_.arcs[y].length; });
  }

  // Removes the candidates still spurs (an earlier removal may have left a
  // junction with two arcs); returns how many.
  uint64_t Prune(const std::vector<uint32_t>& cands) {
    uint64_t pruned = 0;
    for (uint32_t a : cands) {
      BuildArc& arc = g_.arcs[a];
      const bool from_end = degree_[arc.from] == 1;
      const uint32_t end = from_end ? arc.from : arc.to;
      const uint32_t junction = from_end ? arc.to : arc.from;
      if (degree_[end] != 1 || degree_[junction] < 3) continue;
      arc.alive = false;
      arc.chain = {};
      degree_[end] = 0;
      --degree_[junction];
      alive_[end] = 0;
      ++pruned;
    }
    return pruned;
  }

  PixelGraph& g_;
  const size_t nv_;
  std::vector<std::vector<uint32_t>> inc_;  // Arc ends per vertex.
  std::vector<int> degree_;
  std::vector<uint8_t>& alive_;
};

}  // namespace

PixelGraph TraceSkeleton(PixelSkeleton& sk, const std::vector<uint32_t>& skeleton) {
  return Tracer(sk, skeleton).Run();
}

uint64_t PruneSpurs(PixelGraph* g, double min_spur, std::vector<uint8_t>* vertex_alive) {
  return SpurPruner(g, vertex_alive).Run(min_spur);
}

}  // namespace dpnav::planning_internal
