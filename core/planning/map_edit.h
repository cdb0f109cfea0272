// Map edits: boxes to block and boxes to clear, applied to a map to give the
// edited map (a live map's new version).
//
// Boxes are in the map's world coordinates (cells for MovingAI maps), each
// with min < max on both axes and finite. The clears are applied first, then
// the blocks, so where a block and a clear overlap the block wins (the safe
// side for a robot).
// - Rectangle worlds: a block adds the box, cut to the map's extent, as an
//   obstacle. A clear removes the obstacle area inside the closed box: every
//   obstacle O becomes the closure of O minus the box, written as at most four
//   boxes (left, right, below, above the box); what lies on the box's border
//   stays blocked only where O continues outside it. The outside of the map
//   stays blocked whatever a clear says.
// - Grids: a box stands for every cell whose open square meets the box's open
//   interior (a box from (0.5, 0.5) to (1.5, 1.5) covers four cells); a block
//   sets them blocked, a clear sets them free. Boxes reaching past the grid
//   are cut to it.
// A box that does not meet the map's extent is INVALID_ARGUMENT (most likely
// a coordinate mistake), as are NaN, infinite or empty boxes; an edit with
// more than kMaxEditBoxes boxes, or a rectangle world that would exceed
// kMaxObstacles obstacles, is RESOURCE_EXHAUSTED. The result is a pure
// function of the map and the edit (deterministic; obstacle order follows the
// input, callers canonicalise).
//
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_MAP_EDIT_H_
#define DPNAV_CORE_PLANNING_MAP_EDIT_H_

#include <cstddef>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav {

// Boxes per edit (blocks and clears together).
inline constexpr size_t kMaxEditBoxes = 1000;

struct MapEdit {
  std::vector<Box> block;
  std::vector<Box> clear;

  bool empty() const { return block.empty() && clear.empty(); }
};

// INVALID_ARGUMENT / RESOURCE_EXHAUSTED as above; nothing else is checked
// against the map.
absl::Status ValidateMapEdit(const Map& map, const MapEdit& edit);

// The edited map (its name kept). Validates first.
absl::StatusOr<Map> ApplyMapEdit(const Map& map, const MapEdit& edit);

// The part of `obstacle` left when the closed `box` is removed: the closure of
// obstacle \ box as at most four boxes, appended to `out`. `obstacle` itself
// when they do not meet.
void SubtractBox(const Box& obstacle, const Box& box, std::vector<Box>* out);

// The cells [i0, i1) x [j0, j1) of `grid` whose open squares meet the open
// interior of `box`, cut to the grid (empty ranges when none).
struct CellRange {
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
  bool empty() const { return i0 >= i1 || j0 >= j1; }
};
CellRange CellsOverlapping(const OccupancyGrid& grid, const Box& box);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_MAP_EDIT_H_
