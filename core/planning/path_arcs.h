// Paths a robot with a turning radius can drive: the corners of a polyline
// path replaced by circular arcs of radius R joined by tangent segments, with
// optional start and goal headings.
//
// A taut path's corners sit on obstacle corners, so an inner fillet would cut
// into the obstacle. Here each corner (or run of nearby corners turning the
// same way) gets a circle of radius R that holds the corners inside it, pushed
// as far into the turn as it goes: the arc runs around the corners on the
// outside, a hair (a relative 1e-8 or so) off them. Consecutive circles are
// joined by their common tangents (outer for turns the same way, inner for
// opposite turns), so the curve is tangent-continuous with curvature 0 or 1/R.
//
// Freedom: every tangent segment passes the map's exact CollisionChecker; an
// arc passes when it meets none of the blocked set's boxes (obstacles, or a
// grid's blocked cells) grown by a relative 1e-9 and stays that far inside
// the bounds: a certified conservative test, closed-form per box. A corner
// whose arc (or whose tangents) is not free is kept sharp and reported; a
// heading that cannot be met is reported as not honoured.
//
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_PATH_ARCS_H_
#define DPNAV_CORE_PLANNING_PATH_ARCS_H_

#include <cmath>
#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav {

// A circular arc: the points centre + radius * (cos a, sin a) for a from
// start_angle to start_angle + sweep (sweep > 0 counter-clockwise, < 0
// clockwise). radius 0: a sharp corner kept at `centre`.
struct PathArc {
  Vec2 centre{0, 0};
  double radius = 0;
  double start_angle = 0;
  double sweep = 0;
  // The input path's vertices the arc turns around: first .. last (the start
  // heading's arc has 0 .. 0, the goal heading's n-1 .. n-1).
  int first_vertex = 0;
  int last_vertex = 0;

  Vec2 PointAt(double angle) const {
    return centre + radius * Vec2(std::cos(angle), std::sin(angle));
  }
  Vec2 StartPoint() const { return PointAt(start_angle); }
  Vec2 EndPoint() const { return PointAt(start_angle + sweep); }
  double Length() const { return radius * std::abs(sweep); }
};

struct ArcOptions {
  double turning_radius = 0;            // R > 0.
  double start_heading = std::nan("");  // Radians; NaN: free.
  double goal_heading = std::nan("");   // Radians; NaN: free.
  // Blocked cells a grid's arc tests may visit in all (RESOURCE_EXHAUSTED
  // beyond).
  int64_t max_cells_scanned = int64_t{1} << 24;
};

// The driven curve: the start, then for each element of `arcs` a tangent
// segment to its start point and the arc (a point for radius 0), then a
// segment to the goal.
struct ArcPath {
  std::vector<PathArc> arcs;            // In driving order, sharp corners included.
  std::vector<int> kept_corners;        // Input vertices left sharp (no arc fitted).
  double length = 0;                    // Driven length, arcs and segments.
  bool start_heading_honoured = false;  // False too when none was asked.
  bool goal_heading_honoured = false;
};

// INVALID_ARGUMENT unless R is finite and > 0, the headings finite or NaN and
// the path finite and non-empty; RESOURCE_EXHAUSTED past max_cells_scanned.
// The path should be free (a planner's answer); its segments between kept
// corners are reused as they are.
absl::StatusOr<ArcPath> FitArcs(const Map& map, const CollisionChecker& checker,
                                const Polyline& path, const ArcOptions& options);

// Points along the driven curve: every tangent point, and arcs sampled at
// most `step` apart (step > 0). For drawing and for coarse checks.
Polyline SampleArcPath(const Polyline& path, const ArcPath& arcs, double step);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PATH_ARCS_H_
