// The corner (visibility) graph of an edited map derived from the graph of
// the map before the edit, for a live map's new version: the parent's nodes
// and edges away from the change are kept, and only what the change can
// affect is tested again. The result is exactly VisibilityGraph::Build of the
// edited map (the same nodes in the same order, the same edge set; each
// node's edges sorted by target), which tests/core/visibility_update_test.cc
// checks on random worlds, grids and edits.
//
// Why it is exact: whether a point is a node, and its tangent quadrant,
// depend only on the blocked set near the point, and whether a closed
// segment is free only on the blocked set near the segment. Away from the
// closed change boxes both are the parent's. A segment that meets only
// blocked boxes can only lose its freedom, so there only the parent's edges
// are tested again; one that meets a cleared box may gain it, so every
// tangent pair of kept nodes whose segment meets a cleared box is tested.
//
// Pure function: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_UPDATE_H_
#define DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_UPDATE_H_

#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"
#include "core/planning/stop_condition.h"
#include "core/planning/visibility_graph.h"

namespace dpnav::planning_internal {

// Where an edit changed the blocked set, in the edited map's world
// coordinates (the map as planned on, inflated): closed boxes that together
// cover every point whose blocked status changed, blocks and clears apart.
// Boxes larger than needed are allowed (more is tested again, the result is
// the same).
struct MapChange {
  std::vector<Box> blocked;
  std::vector<Box> cleared;
};

// `parent` is the graph of the map before the edit, `map` the map after it
// and `checker` its collision checker. Fails as VisibilityGraph::Build does
// (RESOURCE_EXHAUSTED over its limits, DEADLINE_EXCEEDED / CANCELLED).
absl::StatusOr<VisibilityGraph> UpdateVisibilityGraph(const VisibilityGraph& parent, const Map& map,
                                                      const CollisionChecker& checker,
                                                      const MapChange& change,
                                                      const StopCondition& stop = {});

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_UPDATE_H_
