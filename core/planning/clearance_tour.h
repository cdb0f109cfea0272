// Tours with a wanted clearance c: the tour planned on the map grown by c
// (ClearanceMap), else the tour on the map itself (each leg along the
// skeleton) stitched passage by passage as PlanWithClearance stitches a
// path: stretches free in the grown map re-planned there, the rest kept and
// reported as fallback passages. The points where the tour passes its
// waypoint regions are break points of the stitching (a re-planned stretch
// ends at one and the next starts there), so every region is still visited,
// in order.
//
// Pure function of its arguments: thread-safe.
#ifndef DPNAV_CORE_PLANNING_CLEARANCE_TOUR_H_
#define DPNAV_CORE_PLANNING_CLEARANCE_TOUR_H_

#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "core/planning/tour.h"

namespace dpnav {

struct ClearanceTourResult {
  // The tour; after a fallback its path and length are the stitched ones,
  // `reached` and `pass_points` those of the tour on the map itself (the
  // pass points are vertices of the stitched path).
  TourResult tour;
  std::vector<ClearancePassage> fallbacks;
};

// `grown` must be PreparedMap::Create(ClearanceMap(base.map(), c)).
// INVALID_ARGUMENT unless c is finite and > 0; DEADLINE_EXCEEDED /
// CANCELLED when `stop` fires while stitching (the tour's own outcomes are
// in `tour`). A partial tour (NO_PATH) keeps its partial path, stitched.
absl::StatusOr<ClearanceTourResult> PlanTourWithClearance(const PreparedMap& base,
                                                          const PreparedMap& grown,
                                                          const TourRequest& tour, double clearance,
                                                          const StopCondition& stop = {});

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_CLEARANCE_TOUR_H_
