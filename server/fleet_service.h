// The PlanFleet RPC's work (dpnav.v1): conflict-free timed paths for many
// robots on one registered map, planned by core/fleet (PlanFleet) on the
// server's planning pool.
//
// The reactor (PlannerService::PlanFleet, in fleet_service.cc) calls
// CheckPlanFleet (no map needed) and hands PlanFleetJob to the planning pool;
// the job looks the map up, plans until the request's time limit or shortly
// before the call's deadline (so the best plan found by then is answered, not
// a DEADLINE_EXCEEDED), and returns the status to answer with, mapped through
// status_mapping.h.
//
// Pure functions over shared thread-safe parts (registry, metrics):
// thread-safe.
#ifndef DPNAV_SERVER_FLEET_SERVICE_H_
#define DPNAV_SERVER_FLEET_SERVICE_H_

#include <cstddef>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/planning/stop_condition.h"
#include "dpnav/v1/dpnav.pb.h"
#include "grpcpp/support/status.h"
#include "server/map_registry.h"
#include "server/metrics.h"

namespace dpnav::server {

// PlanFleet's limits (README "Limits"): more robots is RESOURCE_EXHAUSTED
// (never retried), the others INVALID_ARGUMENT.
inline constexpr size_t kFleetMaxRobots = 1000;
inline constexpr double kFleetDefaultTimeLimitS = 10;
inline constexpr double kFleetMaxTimeLimitS = 120;
inline constexpr double kFleetMaxSpeed = 1e9;
// Distinct robot radii in one request: each needs its own grown map for the
// lower bound.
inline constexpr size_t kFleetMaxLowerBoundRadii = 8;

// The reactor's checks: map id, 1..kFleetMaxRobots robots with finite points,
// finite radius >= 0, speed 0 (= 1) or finite > 0, distinct ids; time limit
// finite in [0, kFleetMaxTimeLimitS]; lower_bound with at most
// kFleetMaxLowerBoundRadii distinct radii. INVALID_ARGUMENT otherwise.
absl::Status CheckPlanFleet(const v1::PlanFleetRequest& request);

// The whole job on a worker: the map from `registry` (NOT_FOUND for unknown
// ids), the fleet planned under `call` (the call's deadline and cancel) and
// the time limit, the response filled. Per-robot failures are outcomes in the
// response; CANCELLED when the call was cancelled. `arrival`: when the call
// arrived (queue time). `metrics` may be null.
grpc::Status PlanFleetJob(MapRegistry& registry, Metrics* metrics,
                          const v1::PlanFleetRequest& request, const StopCondition& call,
                          absl::Time arrival, v1::PlanFleetResponse* response);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_FLEET_SERVICE_H_
