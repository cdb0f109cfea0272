#include "core/planning/internal/visibility_grid.h"

#include <cstdlib>
#include <numeric>

namespace dpnav::planning_internal {

PaddedGrid::PaddedGrid(const OccupancyGrid& grid)
    : width_(grid.width),
      height_(grid.height),
      stride_(static_cast<size_t>(grid.width) + 2),
      cells_(stride_ * (static_cast<size_t>(grid.height) + 2), 1) {
  for (int j = 0; j < height_; ++j) {
    const uint8_t* row = grid.blocked.data() + static_cast<size_t>(j) * width_;
    uint8_t* out = cells_.data() + static_cast<size_t>(j + 1) * stride_ + 1;
    for (int i = 0; i < width_; ++i) out[i] = row[i] != 0 ? 1 : 0;
  }
}

bool PaddedGrid::VertexFree(int i, int j) const {
  const bool sw = Blocked(i - 1, j - 1), se = Blocked(i, j - 1);
  const bool nw = Blocked(i - 1, j), ne = Blocked(i, j);
  if (sw && se && nw && ne) return false;
  if (sw && ne && !se && !nw) return false;
  if (se && nw && !sw && !ne) return false;
  return true;
}

// A run along a grid line: each unit piece needs a free cell on one side,
// each vertex on the way must be free (the end points are checked by the caller).
bool PaddedGrid::AxisRunFree(int x0, int y0, int x1, int y1) const {
  if (x0 == x1) {
    const int s = y1 > y0 ? 1 : -1;
    for (int y = y0; y != y1; y += s) {
      const int row = s > 0 ? y : y - 1;
      if (Blocked(x0 - 1, row) && Blocked(x0, row)) return false;
      if (y + s != y1 && !VertexFree(x0, y + s)) return false;
    }
    return true;
  }
  const int s = x1 > x0 ? 1 : -1;
  for (int x = x0; x != x1; x += s) {
    const int col = s > 0 ? x : x - 1;
    if (Blocked(col, y0 - 1) && Blocked(col, y0)) return false;
    if (x + s != x1 && !VertexFree(x + s, y0)) return false;
  }
  return true;
}

bool PaddedGrid::OpenSegmentFree(int x0, int y0, int x1, int y1,
                                 std::pair<int, int>* blocker) const {
  const int dx = x1 - x0, dy = y1 - y0;
  if (dx == 0 && dy == 0) return true;
  if (dx == 0 || dy == 0) return AxisRunFree(x0, y0, x1, y1);
  // The segment repeats the primitive step (a, b) g times; between two
  // lattice points it crosses a + b - 1 cell interiors (a, b coprime, so it
  // never meets a vertex in between) and edges only transversally.
  const int adx = std::abs(dx), ady = std::abs(dy);
  const int g = std::gcd(adx, ady);
  const int a = adx / g, b = ady / g;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const ptrdiff_t step_x = sx, step_y = sy * static_cast<ptrdiff_t>(stride_);
  const uint8_t* base = cells_.data();
  for (int k = 0; k < g; ++k) {
    const int X = x0 + k * sx * a, Y = y0 + k * sy * b;
    if (k > 0 && !VertexFree(X, Y)) return false;
    // The first cell: right/up of (X, Y) going right/up, left/down otherwise.
    const int cx = sx > 0 ? X : X - 1, cy = sy > 0 ? Y : Y - 1;
    const uint8_t* p = base + static_cast<size_t>(cy + 1) * stride_ + static_cast<size_t>(cx + 1);
    // err = (i + 1) * b - (j + 1) * a after i steps in x and j in y: the
    // next line crossed is vertical when err < 0 (never 0 before the end).
    int64_t err = static_cast<int64_t>(b) - a;
    for (int left = a + b - 1;;) {
      if (*p) {
        if (blocker != nullptr) {
          const size_t off = static_cast<size_t>(p - base);
          *blocker = {static_cast<int>(off % stride_) - 1, static_cast<int>(off / stride_) - 1};
        }
        return false;
      }
      if (--left == 0) break;
      if (err < 0) {
        p += step_x;
        err += b;
      } else {
        p += step_y;
        err -= a;
      }
    }
  }
  return true;
}

}  // namespace dpnav::planning_internal
