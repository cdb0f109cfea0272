// Exact, integer-only line-of-sight between grid vertices, for building the
// visibility graph of an occupancy grid. It implements core/collision.h's
// grid semantics (closed blocked cells, the map's outside blocked, no running
// between two blocked cells that share an edge, no passing through a vertex
// that is a diagonal pinch) for segments whose end points are lattice
// vertices, without floating point: tests/core/visibility_graph_test.cc checks
// it against GridCollisionChecker on every vertex pair of small grids.
//
// Immutable after construction; const methods are thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_GRID_H_
#define DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_GRID_H_

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/planning/map.h"

namespace dpnav::planning_internal {

class PaddedGrid {
 public:
  explicit PaddedGrid(const OccupancyGrid& grid);

  int width() const { return width_; }
  int height() const { return height_; }

  // Cell (i, j) for -1 <= i <= width, -1 <= j <= height (the ring outside
  // the map is blocked).
  bool Blocked(int i, int j) const {
    return cells_[static_cast<size_t>(j + 1) * stride_ + static_cast<size_t>(i + 1)] != 0;
  }
  // Number of blocked cells among the four around vertex (i, j),
  // 0 <= i <= width, 0 <= j <= height.
  int BlockedAround(int i, int j) const {
    return Blocked(i - 1, j - 1) + Blocked(i, j - 1) + Blocked(i - 1, j) + Blocked(i, j);
  }
  // Vertex (i, j) is a free point: not surrounded, not a diagonal pinch.
  bool VertexFree(int i, int j) const;
  // The closed segment between vertices (x0, y0) and (x1, y1), both within
  // [0, width] x [0, height], is free.
  bool SegmentFree(int x0, int y0, int x1, int y1) const {
    return VertexFree(x0, y0) && VertexFree(x1, y1) && OpenSegmentFree(x0, y0, x1, y1, nullptr);
  }
  // The same without testing the end points (the caller knows them free).
  // When it fails in a blocked cell's interior and `blocker` is given,
  // *blocker is that cell; otherwise *blocker is left unchanged.
  bool OpenSegmentFree(int x0, int y0, int x1, int y1, std::pair<int, int>* blocker) const;

 private:
  bool AxisRunFree(int x0, int y0, int x1, int y1) const;

  int width_ = 0;
  int height_ = 0;
  size_t stride_ = 0;
  std::vector<uint8_t> cells_;  // (width + 2) x (height + 2), 1 = blocked.
};

// The segment between lattice points (x0, y0) and (x1, y1) passes through
// the open interior of cell (ci, cj). Exact (integer arithmetic).
inline bool SegmentCrossesCell(int x0, int y0, int x1, int y1, int ci, int cj) {
  if (std::max(x0, x1) <= ci || std::min(x0, x1) >= ci + 1 || std::max(y0, y1) <= cj ||
      std::min(y0, y1) >= cj + 1) {
    return false;
  }
  const int64_t dx = x1 - x0, dy = y1 - y0;
  bool pos = false, neg = false;
  for (int k = 0; k < 4; ++k) {
    const int64_t cx = ci + (k == 1 || k == 2), cy = cj + (k >= 2);
    const int64_t o = dx * (cy - y0) - dy * (cx - x0);
    pos = pos || o > 0;
    neg = neg || o < 0;
  }
  return pos && neg;
}

// The cells that most recently blocked a segment from one lattice point, most
// recent first: a cell that blocked one candidate often blocks the next, and
// testing it is one exact integer test instead of a walk.
struct RecentBlockingCells {
  static constexpr int kMax = 4;
  std::pair<int, int> cells[kMax];
  int size = 0;

  // True when one of them blocks the open segment; that one moves to the front.
  bool Block(int xa, int ya, int xb, int yb) {
    for (int k = 0; k < size; ++k) {
      if (SegmentCrossesCell(xa, ya, xb, yb, cells[k].first, cells[k].second)) {
        std::rotate(cells, cells + k, cells + k + 1);  // Move to front.
        return true;
      }
    }
    return false;
  }
  void Add(std::pair<int, int> cell) {
    size = std::min(size + 1, kMax);
    std::rotate(cells, cells + size - 1, cells + size);
    cells[0] = cell;
  }
};

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_GRID_H_
