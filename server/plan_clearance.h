// PlanPath with min_clearance or clearance_weight: the map grown by the
// clearance is prepared for the request (ClearanceMap, not cached), then
// core's PlanWithClearance / PlanWithClearanceWeight (PlanTourWithClearance
// for tours) answers, the fallback passages and the clearance asked for into
// the response. Plain functions: thread-safe.
#ifndef DPNAV_SERVER_PLAN_CLEARANCE_H_
#define DPNAV_SERVER_PLAN_CLEARANCE_H_

#include <cstdint>

#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "core/planning/tour.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace dpnav::server {

// A plain (waypoint-less) request with min_clearance > 0 or
// clearance_weight > 0: fills path, length, outcome, clearance_target and
// clearance_fallbacks.
grpc::Status PlanClearancePath(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                               const StopCondition& stop, int64_t queue_us,
                               v1::PlanPathResponse* response);

// A tour with min_clearance > 0: core's PlanTourWithClearance (on the grown
// map, else the tour on `prepared` stitched passage by passage), one
// clearance_fallbacks entry per passage.
TourResult PlanClearanceTour(const PreparedMap& prepared, const TourRequest& tour, double clearance,
                             const StopCondition& stop, v1::PlanPathResponse* response);

// A tour with clearance_weight w in (0, 1]: the clearance asked for is w
// times the greatest along the skeleton tour (clearance_target); w = 1 is
// that skeleton tour, one fallback passage; otherwise PlanClearanceTour.
TourResult PlanWeightedTour(const PreparedMap& prepared, const TourRequest& tour, double weight,
                            const StopCondition& stop, v1::PlanPathResponse* response);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_PLAN_CLEARANCE_H_
