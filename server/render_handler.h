// The RenderPath RPC's work (dpnav.v1): the picture `dpnav render` draws, made
// on the server's cached PreparedMap with the same core code (core/render.h
// and PlanPicturePaths), as SVG or PNG bytes.
//
// planner_service.cc's reactor calls CheckRenderPath (no map needed) and then
// hands RenderPathJob to the planning pool; the job looks the map up, plans
// and draws under the call's StopCondition (deadline and cancel), and returns
// the status to answer with, mapped through status_mapping.h.
//
// Pure functions over shared thread-safe parts (registry, metrics):
// thread-safe.
#ifndef DPNAV_SERVER_RENDER_HANDLER_H_
#define DPNAV_SERVER_RENDER_HANDLER_H_

#include <cstddef>
#include <cstdint>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "dpnav/v1/dpnav.pb.h"
#include "grpcpp/support/status.h"
#include "server/map_registry.h"
#include "server/metrics.h"

namespace dpnav::server {

// RenderPath's limits (README "Limits"); beyond them INVALID_ARGUMENT.
inline constexpr uint32_t kRenderDefaultSizePx = 1000;
inline constexpr uint32_t kRenderMinSizePx = 16;
inline constexpr uint32_t kRenderMaxSizePx = 4096;
inline constexpr int kRenderMaxPlanners = 4;
inline constexpr uint32_t kRenderDefaultIterationsDrawn = 40;
inline constexpr uint32_t kRenderMaxIterationsDrawn = 200;
inline constexpr size_t kRenderMaxTitleBytes = 200;
inline constexpr size_t kRenderMaxUnitsBytes = 32;

// The reactor's checks: map id, finite points, known and distinct planners
// (at most kRenderMaxPlanners), size_px (0 or 16..4096), iterations_drawn,
// known format, finite non-negative cell size and robot radius, title and
// units lengths. INVALID_ARGUMENT otherwise.
absl::Status CheckRenderPath(const v1::RenderPathRequest& request);

// Plans the skeleton path and each planner's path on `prepared`, draws the
// picture and fills `response`. Planning outcomes that are request-level
// faults (deadline, cancel, invalid DP options) come back as that RPC status;
// the others (no path, start outside the map, ...) are per-path outcomes in
// the response, with the picture still drawn. `metrics` may be null.
grpc::Status RenderPathOnMap(const PreparedMap& prepared, const v1::RenderPathRequest& request,
                             const StopCondition& stop, Metrics* metrics,
                             v1::RenderPathResponse* response);

// The whole job on a worker: the map from `registry` (NOT_FOUND for unknown
// ids), then RenderPathOnMap. `arrival` is when the call arrived (queue time).
grpc::Status RenderPathJob(MapRegistry& registry, Metrics* metrics,
                           const v1::RenderPathRequest& request, const StopCondition& stop,
                           absl::Time arrival, v1::RenderPathResponse* response);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_RENDER_HANDLER_H_
