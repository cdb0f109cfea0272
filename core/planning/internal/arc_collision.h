// The conservative arc test behind FitArcs (path_arcs.h): whether a circular
// arc meets a closed box, an arc's bounding box, and a map's arc check (arcs
// must keep a margin off every obstacle box or blocked cell and inside the
// bounds). ArcFreeTest holds a scan budget: one per FitArcs call, not shared.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_ARC_COLLISION_H_
#define DPNAV_CORE_PLANNING_INTERNAL_ARC_COLLISION_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"
#include "core/planning/path_arcs.h"

namespace dpnav::planning_internal {

// The least box holding the arc (closed form: its ends and the axis points
// it sweeps over).
Box ArcBounds(const PathArc& arc);

// True when some point of the arc lies in the closed box (an end inside, or
// the circle crossing or touching an edge within the arc's angles).
bool ArcMeetsClosedBox(const PathArc& arc, const Box& box);

class ArcFreeTest {
 public:
  // `margin` > 0: how far arcs keep off the blocked set (in each axis).
  ArcFreeTest(const Map& map, double margin, int64_t max_cells_scanned);

  // False when the arc comes within `margin` of a blocked box or the border;
  // RESOURCE_EXHAUSTED once the grid scan budget is spent.
  absl::StatusOr<bool> Free(const PathArc& arc);

 private:
  const Map& map_;
  double margin_;
  int64_t cells_left_;
};

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_ARC_COLLISION_H_
