// The two kinds of map dpnav plans on, in world coordinates.
//
// A RectWorld is the paper's model: the plane [0, width] x [0, height] with
// closed axis-aligned obstacles (already grown by the robot), shifted by
// `origin` (always (0, 0) in the JSON and proto forms; an inflated grid keeps
// its grid's origin). An OccupancyGrid
// is a raster of unit squares scaled by `resolution` and shifted by `origin`:
// cell (i, j) covers [ox + i*res, ox + (i+1)*res] x [oy + j*res, oy + (j+1)*res],
// row j = 0 lowest y. MovingAI maps use origin (0, 0) and resolution 1 with row
// j = the file's row (y down), so world coordinates are the file's cell
// coordinates; ROS maps flip rows so that y points up as in ROS's frame.
//
// Plain values: thread-compatible (const access from many threads is safe).
#ifndef DPNAV_CORE_PLANNING_MAP_H_
#define DPNAV_CORE_PLANNING_MAP_H_

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/planning/geometry.h"

namespace dpnav {

struct RectWorld {
  std::string name;
  double width = 0;
  double height = 0;
  std::vector<Box> obstacles;
  Vec2 origin{0, 0};  // The map is [origin, origin + (width, height)].
};

struct OccupancyGrid {
  std::string name;
  int width = 0;   // Cells along x.
  int height = 0;  // Cells along y.
  double resolution = 1.0;
  Vec2 origin{0, 0};
  std::vector<uint8_t> blocked;  // width * height, row-major, 1 = blocked.

  bool Blocked(int i, int j) const {
    return i < 0 || j < 0 || i >= width || j >= height ||
           blocked[static_cast<size_t>(j) * width + i] != 0;
  }
  Box CellBox(int i, int j) const {
    Vec2 lo = origin + Vec2(i * resolution, j * resolution);
    return Box{lo, lo + Vec2(resolution, resolution)};
  }
  Vec2 CellCenter(int i, int j) const {
    return origin + Vec2((i + 0.5) * resolution, (j + 0.5) * resolution);
  }
};

using Map = std::variant<RectWorld, OccupancyGrid>;

// Limits on what dpnav accepts (documented in README.md).
inline constexpr int64_t kMaxGridCells = int64_t{1} << 26;    // 67M cells (8192^2).
inline constexpr int64_t kMaxRasterCells = int64_t{1} << 24;  // 16.7M cells.
inline constexpr size_t kMaxObstacles = 100000;

const std::string& MapName(const Map& map);
// The map's extent in world coordinates.
Box MapBounds(const Map& map);
// Checks sizes, finiteness and limits; a clear INVALID_ARGUMENT otherwise.
absl::Status ValidateMap(const Map& map);
// A map grown by `robot_radius` (>= 0): boxes grow by r on each side (a
// conservative cover of the disc's Minkowski sum: exact along edges, over by
// at most (sqrt(2) - 1) r < 0.42 r at convex corners). A grid with r > 0
// becomes a RectWorld over the same extent whose boxes are its blocked cells
// (merged into maximal rectangles) grown by r, with the same bound: a
// corridor w cells wide stays open while 2r < w cells. r = 0 returns the map
// unchanged.
absl::StatusOr<Map> InflateMap(const Map& map, double robot_radius);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_MAP_H_
