// Request checks done in the reactor, before a call is queued: everything
// that does not need the map (ids, finite coordinates, known enums, sizes
// against the server's limits). What needs the map (W and cell size against
// its extent, points inside it) is checked on the worker by core.
// INVALID_ARGUMENT for malformed requests, RESOURCE_EXHAUSTED for requests
// over a limit.
//
// Pure functions: thread-safe.
#ifndef DPNAV_SERVER_REQUEST_VALIDATION_H_
#define DPNAV_SERVER_REQUEST_VALIDATION_H_

#include <optional>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/plan_types.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav::server {

// Empty or not of the form m_<32 hex digits>: INVALID_ARGUMENT.
absl::Status CheckMapId(absl::string_view id);
absl::Status CheckPoint(const v1::Point& p, absl::string_view what);
absl::StatusOr<PlannerKind> ToPlannerKind(v1::Planner planner);
absl::Status CheckPlanOptions(const v1::PlanOptions& options);
std::optional<double> RobotRadiusOf(const v1::PlanOptions& options);

// The core request for one query (options already checked).
PlanRequest ToPlanRequest(const v1::PlanOptions& options, const v1::Point& start,
                          const v1::Point& goal);

absl::Status CheckPlanPath(const v1::PlanPathRequest& request);
// The request-level checks of a batch (map id, size, shared options). A
// query's own points are checked by CheckPlanQuery, and a fault there is
// that item's OUTCOME_INVALID_ARGUMENT, not the request's.
absl::Status CheckPlanPaths(const v1::PlanPathsRequest& request, int max_batch);
// queries[k]: INVALID_ARGUMENT when a point is not finite.
absl::Status CheckPlanQuery(const v1::PlanQuery& query, int k);
absl::Status CheckValidatePath(const v1::ValidatePathRequest& request, size_t max_points);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_REQUEST_VALIDATION_H_
