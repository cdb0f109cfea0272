// A proto Waypoint (PlanPath's and RenderPath's orders): its check and its
// conversion to core's DeviationRegion, shared by both RPCs so that they
// accept and read the same waypoints. Plain functions: thread-safe.
#ifndef DPNAV_SERVER_WAYPOINT_FIELDS_H_
#define DPNAV_SERVER_WAYPOINT_FIELDS_H_

#include <string>

#include "absl/status/status.h"
#include "core/planning/tour.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav::server {

// INVALID_ARGUMENT, naming `what`, for a non-finite value, a negative
// deviation, or an ellipse with only one semi-axis.
absl::Status CheckWaypoint(const v1::Waypoint& w, const std::string& what);

// The ellipse (deviation_x, deviation_y) when given, else the disc of
// allowed_deviation (0: the point itself).
DeviationRegion ToDeviationRegion(const v1::Waypoint& w);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_WAYPOINT_FIELDS_H_
