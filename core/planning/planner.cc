#include "core/planning/planner.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/planning/planner_registry.h"

namespace dpnav {
namespace {

PlanResult Fail(PlanOutcome outcome, std::string message) {
  PlanResult r;
  r.outcome = outcome;
  r.message = std::move(message);
  return r;
}

PlanOutcome FromStop(StopReason reason) {
  return reason == StopReason::kCancelled ? PlanOutcome::kCancelled
                                          : PlanOutcome::kDeadlineExceeded;
}

std::string PointText(const Vec2& p) { return absl::StrCat("(", p.x(), ", ", p.y(), ")"); }

// Runs the chosen planner between two free points: its search, then its
// refinement (core/planning/planner_registry.cc).
PlanOutcome RunPlanner(const PreparedMap& map, const PlanRequest& req, const DpOptions& dp,
                       const Vec2& goal, const StopCondition& stop, PlanResult* result) {
  const PlannerInfo& planner = GetPlannerInfo(req.planner);
  const absl::Time t0 = absl::Now();
  Polyline initial;
  PlanOutcome outcome = planner.search(map, req.start, goal, stop, &initial, result);
  const absl::Time t1 = absl::Now();
  result->search_us = absl::ToDoubleMicroseconds(t1 - t0);
  if (outcome != PlanOutcome::kOk) return outcome;
  result->initial_length = PathLength(initial);
  if (planner.refine == nullptr) {
    result->path = std::move(initial);
  } else {
    outcome = planner.refine(map, initial, dp, stop, result);
  }
  result->refine_us = absl::ToDoubleMicroseconds(absl::Now() - t1);
  return outcome;
}

// Candidate goals within `tolerance` of `goal`, nearest first: a polar
// sampling at a step of half the map's finest feature.
std::vector<Vec2> GoalCandidates(const PreparedMap& map, const Vec2& goal, double tolerance) {
  const double step = std::max(map.stats().raster_width > 0
                                   ? MapBounds(map.map()).Width() / map.stats().raster_width / 2
                                   : tolerance / 8,
                               tolerance / 64);
  std::vector<Vec2> out;
  for (double r = step; r <= tolerance + 1e-12; r += step) {
    const int n = std::clamp(static_cast<int>(2 * M_PI * r / step), 8, 256);
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      Vec2 p = goal + r * Vec2(std::cos(a), std::sin(a));
      if (map.checker().PointFree(p)) out.push_back(p);
    }
    if (out.size() > 2048) break;
  }
  return out;
}

}  // namespace

absl::StatusOr<DpOptions> ResolveDpOptions(const PreparedMap& map, PlannerKind planner,
                                           const DpOptions& given) {
  DpOptions o = given;
  if (o.window < 0 || o.window > kMaxWindow) {
    return absl::InvalidArgumentError(
        absl::StrCat("window must be between 1 and ", kMaxWindow, " (got ", o.window, ")"));
  }
  if (!std::isfinite(o.cell_size) || o.cell_size < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell size must be finite and > 0 (got ", o.cell_size, ")"));
  }
  if (o.max_iterations < 0 || o.max_iterations > kMaxDpIterations) {
    return absl::InvalidArgumentError(absl::StrCat("iteration limit must be between 1 and ",
                                                   kMaxDpIterations, " (got ", o.max_iterations,
                                                   ")"));
  }
  if (!std::isfinite(o.tolerance) || o.tolerance < 0) {
    return absl::InvalidArgumentError("tolerance must be finite and >= 0");
  }
  const Box bounds = MapBounds(map.map());
  const double longer = std::max(bounds.Width(), bounds.Height());
  // Requests for planners without DP options are checked the same way, with
  // the default planner's defaults.
  const PlannerInfo& info =
      GetPlannerInfo(GetPlannerInfo(planner).uses_dp_options ? planner : PlanRequest().planner);
  if (o.window == 0) o.window = info.default_window;
  if (o.cell_size == 0) {
    // The paper's 100 mm on a 13 m plane; grids: one cell.
    if (std::holds_alternative<RectWorld>(map.map())) {
      o.cell_size = longer / 130.0;
    } else {
      o.cell_size = std::get<OccupancyGrid>(map.map()).resolution;
    }
  }
  if (o.cell_size > longer) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell size ", o.cell_size, " is larger than the map"));
  }
  if (o.max_iterations == 0) o.max_iterations = info.default_max_iterations;
  if (o.tolerance == 0) o.tolerance = longer * 1e-9;
  return o;
}

PlanResult Plan(const PreparedMap& map, const PlanRequest& req, const StopCondition& stop) {
  const absl::Time t0 = absl::Now();
  const CollisionChecker& checker = map.checker();
  if (!IsFinite(req.start)) return Fail(PlanOutcome::kInvalidArgument, "start is not finite");
  if (!IsFinite(req.goal)) return Fail(PlanOutcome::kInvalidArgument, "goal is not finite");
  if (!std::isfinite(req.goal_tolerance) || req.goal_tolerance < 0) {
    return Fail(PlanOutcome::kInvalidArgument, "goal tolerance must be finite and >= 0");
  }
  DpOptions dp;
  if (GetPlannerInfo(req.planner).uses_dp_options) {
    auto resolved = ResolveDpOptions(map, req.planner, req.dp);
    if (!resolved.ok()) {
      return Fail(PlanOutcome::kInvalidArgument, std::string(resolved.status().message()));
    }
    dp = *resolved;
  }
  if (!checker.Inside(req.start)) {
    return Fail(PlanOutcome::kStartOutsideMap,
                absl::StrCat("start ", PointText(req.start), " is outside the map"));
  }
  if (!checker.PointFree(req.start)) {
    return Fail(PlanOutcome::kStartOccupied,
                absl::StrCat("start ", PointText(req.start), " is inside an obstacle"));
  }
  const double tol = req.goal_tolerance;
  const bool goal_inside = checker.Inside(req.goal);
  if (!goal_inside && tol == 0) {
    return Fail(PlanOutcome::kGoalOutsideMap,
                absl::StrCat("goal ", PointText(req.goal), " is outside the map"));
  }
  const bool goal_free = goal_inside && checker.PointFree(req.goal);
  if (!goal_free && tol == 0) {
    return Fail(PlanOutcome::kGoalOccupied,
                absl::StrCat("goal ", PointText(req.goal), " is inside an obstacle"));
  }

  PlanResult result;
  PlanOutcome outcome = PlanOutcome::kNoPath;
  result.goal_used = req.goal;
  if (goal_free) {
    outcome = RunPlanner(map, req, dp, req.goal, stop, &result);
  }
  if (outcome == PlanOutcome::kNoPath && tol > 0) {
    // Nearest reachable free point within the tolerance.
    for (const Vec2& g : GoalCandidates(map, req.goal, tol)) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        outcome = FromStop(why);
        break;
      }
      PlanResult attempt;
      attempt.counters = result.counters;
      PlanOutcome o = RunPlanner(map, req, dp, g, stop, &attempt);
      if (o == PlanOutcome::kNoPath) {
        result.counters = attempt.counters;
        continue;
      }
      result = std::move(attempt);
      result.goal_adjusted = true;
      result.goal_used = g;
      outcome = o;
      break;
    }
    if (outcome == PlanOutcome::kNoPath && !goal_inside) {
      outcome = PlanOutcome::kGoalOutsideMap;
    } else if (outcome == PlanOutcome::kNoPath && !goal_free) {
      outcome = PlanOutcome::kGoalOccupied;
    }
  }
  result.outcome = outcome;
  result.total_us = absl::ToDoubleMicroseconds(absl::Now() - t0);
  switch (outcome) {
    case PlanOutcome::kOk:
      result.length = PathLength(result.path);
      if (result.goal_adjusted) {
        result.message =
            absl::StrCat("goal moved to ", PointText(result.goal_used), " within the tolerance");
      }
      break;
    case PlanOutcome::kNoPath:
      result.message =
          absl::StrCat("no path from ", PointText(req.start), " to ", PointText(req.goal));
      result.path.clear();
      break;
    case PlanOutcome::kGoalOutsideMap:
    case PlanOutcome::kGoalOccupied:
      result.message = absl::StrCat("goal ", PointText(req.goal),
                                    " is not free and no reachable free point lies within ", tol);
      result.path.clear();
      break;
    case PlanOutcome::kDeadlineExceeded:
      result.message = "deadline exceeded while planning";
      result.path.clear();
      break;
    case PlanOutcome::kCancelled:
      result.message = "cancelled while planning";
      result.path.clear();
      break;
    default:
      result.path.clear();
      break;
  }
  return result;
}

}  // namespace dpnav
