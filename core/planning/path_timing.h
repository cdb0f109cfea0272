// Headings and arrival times along a polyline path. With a speed limit v and
// an acceleration limit a (0: none), the robot drives each segment with a
// trapezoid (or triangle) speed profile, starting and stopping at every
// vertex (a corner of a polyline cannot be driven through at speed).
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_PATH_TIMING_H_
#define DPNAV_CORE_PLANNING_PATH_TIMING_H_

#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/geometry.h"

namespace dpnav {

// Per vertex, the heading in radians (atan2, in [-pi, pi]): the direction of
// the segment leaving it; at the last vertex the requested goal heading when
// finite, else the direction of the segment arriving. Zero-length segments
// take the heading of the next one (a path of one point: the goal heading,
// or 0).
std::vector<double> PathHeadings(const Polyline& path, double goal_heading);

// Seconds to drive a segment of `length` from rest to rest.
double SegmentTime(double length, double speed, double acceleration);

struct PathTiming {
  std::vector<double> arrival_s;  // Per vertex, from 0 at the start.
  double eta_s = 0;               // Arrival at the last vertex.
};

// INVALID_ARGUMENT unless speed > 0 and acceleration >= 0, both finite.
absl::StatusOr<PathTiming> TimePath(const Polyline& path, double speed, double acceleration);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PATH_TIMING_H_
