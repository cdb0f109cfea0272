// The joint tour search behind PlanTour (see tour.cc for the method): A*
// over (regions passed, node) on the corner visibility graph extended by the
// start and candidate points of each region, then a continuous refinement of
// the pass-through points. Pure functions of their arguments: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_TOUR_SEARCH_H_
#define DPNAV_CORE_PLANNING_INTERNAL_TOUR_SEARCH_H_

#include <vector>

#include "core/planning/collision.h"
#include "core/planning/stop_condition.h"
#include "core/planning/tour.h"
#include "core/planning/visibility_graph.h"

namespace dpnav::planning_internal {

// Boundary points sampled per non-point region (the refinement moves them).
inline constexpr int kBoundarySamples = 32;

// A region's candidate points: the centre, then kBoundarySamples points on
// its boundary at equal angles (a point region: the point).
std::vector<Vec2> RegionCandidates(const DeviationRegion& region);

// The shortest path from `start` through `regions` in order (the last one is
// the goal's region), refined. NO_PATH with `reached` and the path to the
// last region passed when the search runs out.
TourResult SearchTour(const VisibilityGraph& graph, const CollisionChecker& checker,
                      const Vec2& start, const std::vector<DeviationRegion>& regions,
                      const StopCondition& stop);

// Moves every vertex of `path` that is a region's pass-through point on that
// region's boundary (`region_of_vertex[i]`, -1 for none) to shorten the path,
// and drops vertices a free shortcut makes unneeded, keeping every segment
// free and all `regions` passed in order.
void RefineTour(const CollisionChecker& checker, const std::vector<DeviationRegion>& regions,
                std::vector<int>* region_of_vertex, Polyline* path);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_TOUR_SEARCH_H_
