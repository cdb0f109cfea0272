// PlanPath's order fields (waypoints with allowed deviations, goal heading,
// speed and acceleration, the goal's region, turning radius and start
// heading): their checks, the conversion to
// core's TourRequest, and the planning of an order once the prepared map is
// in hand. Plain functions: thread-safe.
#ifndef DPNAV_SERVER_PLAN_ORDERS_H_
#define DPNAV_SERVER_PLAN_ORDERS_H_

#include <cstdint>

#include "absl/status/status.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "core/planning/tour.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "server/metrics.h"

namespace dpnav::server {

// True when the request uses any order field (then PlanOrderOnMap answers).
bool HasOrderFields(const v1::PlanPathRequest& request);

// INVALID_ARGUMENT for non-finite values, negative or half-zero deviations,
// more than kMaxTourWaypoints waypoints, a negative speed or acceleration.
absl::Status CheckOrderFields(const v1::PlanPathRequest& request);

TourRequest ToTourRequest(const v1::PlanPathRequest& request);

// Plans the order (a tour with waypoints, else Plan()) and fills the
// response, headings, times and clearance included.
grpc::Status PlanOrderOnMap(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                            const StopCondition& stop, int64_t queue_us, Metrics* metrics,
                            v1::PlanPathResponse* response);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_PLAN_ORDERS_H_
