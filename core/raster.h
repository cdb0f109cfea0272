// Rasterising a map's free space (paper III.1, the thinning algorithm's input).
// The raster is conservative: a cell is free only when no obstacle's interior
// meets it, so every free raster cell's centre is free in the exact map.
// Plain values: thread-compatible.
#ifndef DPNAV_CORE_RASTER_H_
#define DPNAV_CORE_RASTER_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/geometry.h"
#include "core/map.h"

namespace dpnav {

// Cell (i, j) covers [origin + (i, j) * resolution, origin + (i+1, j+1) * res],
// row j = 0 lowest y, as OccupancyGrid.
struct Raster {
  int width = 0;
  int height = 0;
  double resolution = 1.0;
  Vec2 origin{0, 0};
  std::vector<uint8_t> free;  // width * height, row-major, 1 = free.

  bool Free(int i, int j) const {
    return i >= 0 && j >= 0 && i < width && j < height &&
           free[static_cast<size_t>(j) * width + i] != 0;
  }
  Vec2 CellCenter(int i, int j) const {
    return origin + Vec2((i + 0.5) * resolution, (j + 0.5) * resolution);
  }
  // The cell holding world point p (clamped to the raster).
  void CellOf(const Vec2& p, int* i, int* j) const;
};

// The default raster cell for a rectangle world: the longer side in about
// 1024 cells (a grid map always uses its own cells).
double DefaultRasterResolution(const RectWorld& world);

// Rasterises `map` (already inflated). `resolution` applies to rectangle
// worlds (0 = default); grids are taken cell for cell. Fails with
// RESOURCE_EXHAUSTED past kMaxRasterCells / kMaxGridCells.
absl::StatusOr<Raster> RasterizeMap(const Map& map, double resolution);

}  // namespace dpnav

#endif  // DPNAV_CORE_RASTER_H_
