#include "core/fleet/reserve.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/fleet/internal/roadmap.h"
#include "core/fleet/internal/sipp.h"

namespace dpnav {
namespace {

using fleet_internal::kForever;
using fleet_internal::ReservationTable;
using fleet_internal::Roadmap;
using fleet_internal::RobotSearch;
using fleet_internal::SearchResult;

bool ValidReserved(const ReservedPath& r) {
  if (r.path.empty() || !std::isfinite(r.radius) || r.radius < 0) return false;
  for (size_t k = 0; k < r.path.size(); ++k) {
    if (!IsFinite(r.path[k].p) || !std::isfinite(r.path[k].t)) return false;
    if (k > 0 && r.path[k].t < r.path[k - 1].t) return false;
  }
  return true;
}

// `path` from time `t0` on, with t0 moved to 0: the part before t0 cut off
// (the point at t0 interpolated), a path that ended before t0 reduced to its
// stay at the last point.
TimedPath FromTime(const TimedPath& path, double t0) {
  TimedPath out;
  if (path.back().t <= t0) {
    out.push_back({path.back().p, 0});
    return out;
  }
  for (size_t k = 0; k < path.size(); ++k) {
    if (path[k].t < t0) continue;
    if (out.empty() && k > 0 && path[k - 1].t < t0) {
      const TimedPoint& a = path[k - 1];
      const TimedPoint& b = path[k];
      const double f = (t0 - a.t) / (b.t - a.t);
      out.push_back({a.p + (b.p - a.p) * f, 0});
    }
    out.push_back({path[k].p, path[k].t - t0});
  }
  return out;
}

RobotOutcome StopOutcome(const StopCondition& stop) {
  return stop.Check() == StopReason::kCancelled ? RobotOutcome::kCancelled
                                                : RobotOutcome::kDeadlineExceeded;
}

AroundReservedResult Fail(RobotOutcome outcome, std::string message) {
  AroundReservedResult r;
  r.outcome = outcome;
  r.message = std::move(message);
  return r;
}

// The robot's own checks, before any roadmap: bad input or outside the map.
std::optional<AroundReservedResult> CheckInput(const Map& map, const FleetRobot& robot,
                                               double depart,
                                               absl::Span<const ReservedPath> reserved) {
  const Box bounds = MapBounds(map);
  const double extent = std::max(bounds.Width(), bounds.Height());
  if (!IsFinite(robot.start) || !IsFinite(robot.goal) || !std::isfinite(robot.radius) ||
      robot.radius < 0 || robot.radius > extent || !std::isfinite(robot.speed) ||
      robot.speed <= 0 || !std::isfinite(depart)) {
    return Fail(RobotOutcome::kInvalidArgument,
                "start, goal, radius (0 to the map's extent), speed (> 0) and departure must be "
                "finite");
  }
  for (size_t k = 0; k < reserved.size(); ++k) {
    if (!ValidReserved(reserved[k])) {
      return Fail(RobotOutcome::kInvalidArgument,
                  absl::StrCat("reserved path ", k, ": empty, not finite or times decrease"));
    }
  }
  if (!bounds.ContainsClosed(robot.start)) return Fail(RobotOutcome::kStartOutsideMap, "");
  if (!bounds.ContainsClosed(robot.goal)) return Fail(RobotOutcome::kGoalOutsideMap, "");
  return std::nullopt;
}

}  // namespace

AroundReservedResult PlanAroundReserved(const Map& map, const FleetRobot& robot, double depart,
                                        absl::Span<const ReservedPath> reserved,
                                        const FleetOptions& options, const StopCondition& stop) {
  if (absl::Status st = ValidateMap(map); !st.ok()) {
    return Fail(RobotOutcome::kInvalidArgument, std::string(st.message()));
  }
  if (auto bad = CheckInput(map, robot, depart, reserved)) return *std::move(bad);
  const Box bounds = MapBounds(map);
  double lattice = options.lattice_spacing;
  if (lattice == 0) {
    const auto* grid = std::get_if<OccupancyGrid>(&map);
    lattice = grid != nullptr ? grid->resolution : std::max(bounds.Width(), bounds.Height()) / 128;
  }
  auto rm = Roadmap::Build(map, robot.radius, {robot.start, robot.goal}, lattice, stop);
  if (!rm.ok()) {
    if (absl::IsDeadlineExceeded(rm.status()) || absl::IsCancelled(rm.status())) {
      return Fail(StopOutcome(stop), std::string(rm.status().message()));
    }
    return Fail(RobotOutcome::kInvalidArgument, absl::StrCat("roadmap: ", rm.status().message()));
  }
  const int s = (*rm)->extra_node(0), g = (*rm)->extra_node(1);
  if (s < 0) return Fail(RobotOutcome::kStartOccupied, "");
  if (g < 0) return Fail(RobotOutcome::kGoalOccupied, "");
  auto to_goal = (*rm)->DistancesFrom(g, stop);
  if (!to_goal.ok()) return Fail(StopOutcome(stop), std::string(to_goal.status().message()));
  if ((*to_goal)[s] == kForever) return Fail(RobotOutcome::kNoPath, "no path even alone");

  // The reserved robots on a clock whose 0 is the departure.
  double max_radius = robot.radius;
  for (const ReservedPath& r : reserved) max_radius = std::max(max_radius, r.radius);
  ReservationTable table(bounds, max_radius);
  for (size_t k = 0; k < reserved.size(); ++k) {
    table.Add(static_cast<int>(k), FromTime(reserved[k].path, depart), reserved[k].radius);
  }
  RobotSearch search;
  search.start = s;
  search.goal = g;
  search.radius = robot.radius;
  search.speed = robot.speed;
  search.to_goal = &*to_goal;
  search.max_expansions = options.max_expansions_per_robot;
  TimedPath path;
  switch (fleet_internal::SearchRobot(**rm, search, table, stop, &path)) {
    case SearchResult::kFound:
      break;
    case SearchResult::kStopped:
      return Fail(StopOutcome(stop), "stopped before a path was found");
    case SearchResult::kNoPath:
    case SearchResult::kExhausted:
      return Fail(RobotOutcome::kNoConflictFreePath,
                  "the reserved paths leave no conflict-free path");
  }
  AroundReservedResult out;
  out.outcome = RobotOutcome::kOk;
  for (TimedPoint& p : path) p.t += depart;
  out.arrival = path.back().t;
  out.path = std::move(path);
  return out;
}

}  // namespace dpnav
