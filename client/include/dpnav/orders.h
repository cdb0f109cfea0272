// Building PlanPath orders (tours through waypoints with allowed deviations,
// goal heading, speed, turning radius): the waypoint messages, the driven
// curve of an answer with arcs, and the "X,Y[,R]" text the CLI
// takes. Send the request with Client::PlanPath. Plain functions: thread-safe.
#ifndef DPNAV_CLIENT_INCLUDE_DPNAV_ORDERS_H_
#define DPNAV_CLIENT_INCLUDE_DPNAV_ORDERS_H_

#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav {

// A waypoint passed within `allowed_deviation` (a disc; 0: through the point).
v1::Waypoint MakeWaypoint(double x, double y, double allowed_deviation = 0);
// A waypoint passed within the axis-aligned ellipse of semi-axes rx, ry.
v1::Waypoint MakeEllipseWaypoint(double x, double y, double rx, double ry);

// "X,Y" (through the point), "X,Y,R" (a disc) or "X,Y,RX,RY" (an ellipse);
// INVALID_ARGUMENT for anything else, non-finite or negative values.
absl::StatusOr<v1::Waypoint> ParseWaypoint(absl::string_view text);

// Points along an answer's driven curve (with turning_radius > 0): the path
// start, each arc's ends with points at most `step` apart between (step > 0;
// a kept corner once), the goal. Without arcs: the path's vertices.
std::vector<v1::Point> DrivenPath(const v1::PlanPathResponse& response, double step);

// Appends the waypoints to the request (the server checks their limit).
void AddWaypoint(const v1::Waypoint& waypoint, v1::PlanPathRequest* request);

}  // namespace dpnav

#endif  // DPNAV_CLIENT_INCLUDE_DPNAV_ORDERS_H_
