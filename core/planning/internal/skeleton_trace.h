// The first steps of building the skeleton graph: the thinned raster as a
// pixel skeleton with neighbour queries (pinch-aware for grids), traced into
// a pixel graph (vertices at junction clusters and end points, arcs as pixel
// chains), and short spurs pruned. SkeletonGraph::Build
// (skeleton_graph_build.cc) turns the result into the graph.
//
// One build uses them on one thread; nothing is shared.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_SKELETON_TRACE_H_
#define DPNAV_CORE_PLANNING_INTERNAL_SKELETON_TRACE_H_

#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/planning/geometry.h"
#include "core/planning/internal/skeleton_shared.h"
#include "core/planning/raster.h"

namespace dpnav::planning_internal {

// Per-pixel flags while the graph is extracted.
inline constexpr uint8_t kSk = 1;       // Skeleton pixel.
inline constexpr uint8_t kNode = 2;     // Degree != 2 (or the vertex put on a cycle).
inline constexpr uint8_t kVisited = 4;  // Chain pixel already on an arc.
inline constexpr uint8_t kIndexed = 8;  // Already in the spatial index.

// Bit b of word w = (v[64 w + b] != 0).
std::vector<uint64_t> PackNonZero(const std::vector<uint8_t>& v);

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

// Traces vertices and arcs in the thinned raster (the pixels of `skeleton`,
// ascending): pixels of degree != 2 are node pixels; each cluster of
// touching junction pixels becomes one vertex, every other node pixel its
// own; arcs are the chains between them, and a cycle without a junction
// gets a vertex of its own.
PixelGraph TraceSkeleton(PixelSkeleton& sk, const std::vector<uint32_t>& skeleton);

// Prunes spurs shorter than `min_spur` (an end point's arc whose other end is
// a junction), merging vertices left with two arc ends, until stable.
// *vertex_alive gets one flag per vertex; returns the spurs pruned.
uint64_t PruneSpurs(PixelGraph* g, double min_spur, std::vector<uint8_t>* vertex_alive);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_SKELETON_TRACE_H_
