// An animated SVG of a fleet's timed paths, for people: the map (grid cells
// or rectangle obstacles), each robot's route as a thin polyline, its start
// (square) and goal (ring), and a disc of the robot's radius per robot that
// moves along its timed path (SMIL animateMotion, linear between the path's
// points, waits included), all on one clock that repeats after the latest
// arrival plus a pause.
//
// Element classes (stable; tests rely on them):
//   path.grid-blocked (one element) or rect.obstacle (one per obstacle)
//   polyline.fleet-route, rect.fleet-start, circle.fleet-goal: one per robot
//   circle.fleet-robot: one per robot (data-label), holding one
//   animateMotion.fleet-motion whose values are the path's points in pixels
//   and keyTimes the path's times over the animation's duration
//   text.fleet-clock: the duration in the title line
//
// Pure functions of their inputs: thread-safe.
#ifndef DPNAV_CORE_RENDER_FLEET_SVG_H_
#define DPNAV_CORE_RENDER_FLEET_SVG_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"
#include "core/render/render.h"

namespace dpnav {

struct FleetSvgRobot {
  std::string label;          // Shown on hover (data-label and a <title>).
  std::vector<Vec2> points;   // The timed path's points,
  std::vector<double> times;  // and their times (seconds, non-decreasing, from 0).
  double radius = 0;
};

struct FleetSvgOptions {
  int size_px = 800;  // The longer side of the map area (16..16384).
  YAxis y_axis = YAxis::kUp;
  std::string title;         // Empty: the map's name.
  double pause_s = 1;        // Still at the goals before the animation repeats.
  double seconds_per_s = 1;  // Animation seconds per plan second (> 0).
};

// The picture. INVALID_ARGUMENT for an invalid map or options, or a robot
// whose points and times differ in number, are empty or not finite, or whose
// times decrease or start below 0.
absl::StatusOr<std::string> RenderFleetSvg(const Map& map, absl::Span<const FleetSvgRobot> robots,
                                           const FleetSvgOptions& options);

}  // namespace dpnav

#endif  // DPNAV_CORE_RENDER_FLEET_SVG_H_
