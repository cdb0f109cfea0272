// Merging the set cells of a row-major raster into few rectangles, so that a
// picture of a big grid stays small (core/render.cc). Pure: thread-safe.
#ifndef DPNAV_CORE_RENDER_INTERNAL_RENDER_CELLS_H_
#define DPNAV_CORE_RENDER_INTERNAL_RENDER_CELLS_H_

#include <cstdint>
#include <vector>

namespace dpnav::render_internal {

// Cells [i, i + w) x [j, j + h).
struct CellRect {
  int i = 0;
  int j = 0;
  int w = 0;
  int h = 0;
};

// The nonzero cells of `cells` (width * height, row-major) as disjoint
// rectangles: the runs of each row, where a run equal to the one above it
// extends that rectangle downwards. Their union is exactly the set cells.
std::vector<CellRect> MergeCells(int width, int height, const std::vector<uint8_t>& cells);

}  // namespace dpnav::render_internal

#endif  // DPNAV_CORE_RENDER_INTERNAL_RENDER_CELLS_H_
