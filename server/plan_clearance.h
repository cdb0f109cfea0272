// PlanPath with min_clearance: the map grown by the clearance is prepared for
// the request (ClearanceMap, not cached), then core's PlanWithClearance (or
// PlanTourWithClearance for tours) answers, the fallback passages into the
// response. Plain functions: thread-safe.
#ifndef DPNAV_SERVER_PLAN_CLEARANCE_H_
#define DPNAV_SERVER_PLAN_CLEARANCE_H_

#include <cstdint>

#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "core/planning/tour.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace dpnav::server {

// A plain (waypoint-less) request with min_clearance > 0: fills path,
// length, outcome and clearance_fallbacks.
grpc::Status PlanClearancePath(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                               const StopCondition& stop, int64_t queue_us,
                               v1::PlanPathResponse* response);

// A tour with min_clearance > 0: core's PlanTourWithClearance (on the grown
// map, else the tour on `prepared` stitched passage by passage), one
// clearance_fallbacks entry per passage.
TourResult PlanClearanceTour(const PreparedMap& prepared, const TourRequest& tour, double clearance,
                             const StopCondition& stop, v1::PlanPathResponse* response);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_PLAN_CLEARANCE_H_
