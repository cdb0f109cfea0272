// RenderPath's order fields (waypoints with deviations, turning radius and
// headings, the clearance point): their checks and the order layer they add
// to a picture (core/render/render.h). Plain functions: thread-safe.
#ifndef DPNAV_SERVER_RENDER_ORDERS_H_
#define DPNAV_SERVER_RENDER_ORDERS_H_

#include "absl/status/status.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "core/render/render.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav::server {

// INVALID_ARGUMENT for more than kMaxTourWaypoints waypoints, non-finite or
// negative values, a clearance_weight outside [0, 1], or both min_clearance
// and clearance_weight set.
absl::Status CheckRenderOrder(const v1::RenderPathRequest& request);

// With waypoints: the tour planned (dp_plus) and appended to input->paths as
// "tour"; then the order layer for the last path. Errors from the tour's
// planning (deadline, cancel) and from FitArcs.
absl::Status AddRenderOrder(const PreparedMap& prepared, const v1::RenderPathRequest& request,
                            const StopCondition& stop, RenderInput* input);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_RENDER_ORDERS_H_
