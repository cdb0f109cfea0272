// Rasterising a map's free space (paper III.1, the thinning algorithm's input).
//
// The raster is conservative: a rectangle-world cell is free only when it lies
// inside the map, no obstacle's open interior meets the cell's closed square
// and no pinch of core/collision.h lies on it, so every free cell (centre,
// and any segment inside the union of two 8-adjacent free cells) is free in
// the exact map; seams between touching boxes stay closed. A grid map is copied cell for
// cell; there two free cells that touch only at a corner whose two other cells
// are blocked are NOT connected (core/collision.h forbids that diagonal pinch),
// which `diagonal_pinch_blocked` tells the thinning and graph code.
//
// Plain values and pure functions: thread-compatible / thread-safe.
#ifndef DPNAV_CORE_PLANNING_RASTER_H_
#define DPNAV_CORE_PLANNING_RASTER_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav {

// Cell (i, j) covers [origin + (i, j) * resolution, origin + (i+1, j+1) * res],
// row j = 0 lowest y, as OccupancyGrid.
struct Raster {
  int width = 0;
  int height = 0;
  double resolution = 1.0;
  Vec2 origin{0, 0};
  std::vector<uint8_t> free;  // width * height, row-major, 1 = free.
  // True for rasters of grid maps: diagonal neighbours whose two shared
  // orthogonal neighbours are both blocked are not adjacent (see above).
  bool diagonal_pinch_blocked = false;

  bool Free(int i, int j) const {
    return i >= 0 && j >= 0 && i < width && j < height &&
           free[static_cast<size_t>(j) * width + i] != 0;
  }
  Vec2 CellCenter(int i, int j) const {
    return origin + Vec2((i + 0.5) * resolution, (j + 0.5) * resolution);
  }
  // The cell holding world point p (clamped to the raster; NaN maps to 0).
  void CellOf(const Vec2& p, int* i, int* j) const;
};

// Default cells along the longer side of a rectangle world.
inline constexpr int kDefaultRasterCells = 1024;

// The default raster cell for a rectangle world: the longer side in
// kDefaultRasterCells cells (a grid map always uses its own cells).
double DefaultRasterResolution(const RectWorld& world);

// Rasterises `map` (already inflated). `resolution` applies to rectangle
// worlds (0 = default; negative or non-finite: INVALID_ARGUMENT); grids are
// taken cell for cell. Fails with RESOURCE_EXHAUSTED past kMaxRasterCells
// (rectangle worlds) / kMaxGridCells (grids).
absl::StatusOr<Raster> RasterizeMap(const Map& map, double resolution);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_RASTER_H_
