#include "core/planning/planner.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>
#include <vector>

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

// How far a goal-tolerance answer may be from the nearest reachable free
// point: candidates are also tried this far off each exact one (a corner or
// a point on an edge may itself be blocked or pinched while points next to
// it are free). A fraction of the map's extent.
double GoalAccuracy(const PreparedMap& map) {
  const Box b = MapBounds(map.map());
  return 1e-6 * std::max(b.Width(), b.Height());
}

// The axis-aligned edges near a goal and the points the exact candidates
// start from (see GoalCandidates).
struct NearEdges {
  struct Edge {
    Vec2 a, b;  // Axis-aligned.
  };
  std::vector<Edge> horizontal, vertical;
  std::vector<Vec2> base;

  void AddBox(const Box& b) {
    horizontal.push_back({b.min, Vec2(b.max.x(), b.min.y())});
    horizontal.push_back({Vec2(b.min.x(), b.max.y()), b.max});
    vertical.push_back({b.min, Vec2(b.min.x(), b.max.y())});
    vertical.push_back({Vec2(b.max.x(), b.min.y()), b.max});
    for (const Vec2& c : {b.min, b.max, Vec2(b.min.x(), b.max.y()), Vec2(b.max.x(), b.min.y())}) {
      base.push_back(c);
    }
  }
};

// Edges near the goal, at most this many boxes (a huge tolerance on a big
// map is answered from the nearest ones).
constexpr size_t kMaxGoalBoxes = 1 << 16;

void AddNearObstacles(const RectWorld& w, const Vec2& goal, double tolerance, NearEdges* edges) {
  std::vector<std::pair<double, size_t>> boxes;
  for (size_t k = 0; k < w.obstacles.size(); ++k) {
    const Box& b = w.obstacles[k];
    const double d = (goal.cwiseMax(b.min).cwiseMin(b.max) - goal).norm();
    if (d <= tolerance) boxes.emplace_back(d, k);
  }
  std::sort(boxes.begin(), boxes.end());
  if (boxes.size() > kMaxGoalBoxes) boxes.resize(kMaxGoalBoxes);
  for (const auto& [d, k] : boxes) edges->AddBox(w.obstacles[k]);
}

void AddNearCells(const OccupancyGrid& g, const Vec2& goal, double tolerance, NearEdges* edges) {
  const double r = g.resolution;
  // The cells within the tolerance's square, clamped in double first (a huge
  // tolerance must not overflow the cast).
  auto cell = [r](double v, int n) {
    return static_cast<int>(std::clamp(std::floor(v / r), 0.0, static_cast<double>(n - 1)));
  };
  const int i0 = cell(goal.x() - tolerance - g.origin.x(), g.width);
  const int j0 = cell(goal.y() - tolerance - g.origin.y(), g.height);
  const int i1 = cell(goal.x() + tolerance - g.origin.x(), g.width);
  const int j1 = cell(goal.y() + tolerance - g.origin.y(), g.height);
  size_t boxes = 0;
  for (int j = j0; j <= j1 && boxes < kMaxGoalBoxes; ++j) {
    for (int i = i0; i <= i1 && boxes < kMaxGoalBoxes; ++i) {
      if (!g.Blocked(i, j)) continue;
      const Box b{g.origin + Vec2(i * r, j * r), g.origin + Vec2((i + 1) * r, (j + 1) * r)};
      if ((goal.cwiseMax(b.min).cwiseMin(b.max) - goal).norm() > tolerance) continue;
      edges->AddBox(b);
      ++boxes;
    }
  }
}

// The goal's projections onto every edge, and (rectangle worlds: a grid's
// edges meet at its corners) every crossing of a horizontal with a vertical
// edge.
void AddProjectionsAndCrossings(const Vec2& goal, bool crossings, NearEdges* e) {
  for (const NearEdges::Edge& h : e->horizontal) {
    e->base.push_back(Vec2(
        std::clamp(goal.x(), std::min(h.a.x(), h.b.x()), std::max(h.a.x(), h.b.x())), h.a.y()));
  }
  for (const NearEdges::Edge& v : e->vertical) {
    e->base.push_back(Vec2(
        v.a.x(), std::clamp(goal.y(), std::min(v.a.y(), v.b.y()), std::max(v.a.y(), v.b.y()))));
  }
  constexpr size_t kMaxCrossingPairs = size_t{1} << 24;
  if (!crossings || e->horizontal.size() * e->vertical.size() > kMaxCrossingPairs) return;
  for (const NearEdges::Edge& h : e->horizontal) {
    for (const NearEdges::Edge& v : e->vertical) {
      const double x = v.a.x(), y = h.a.y();
      if (x >= std::min(h.a.x(), h.b.x()) && x <= std::max(h.a.x(), h.b.x()) &&
          y >= std::min(v.a.y(), v.b.y()) && y <= std::max(v.a.y(), v.b.y())) {
        e->base.emplace_back(x, y);
      }
    }
  }
}

// The free points among `base` and their nudges by `delta` in the eight
// directions, within the tolerance, nearest the goal first, without repeats.
std::vector<Vec2> NearestFree(const CollisionChecker& checker, const std::vector<Vec2>& base,
                              const Vec2& goal, double tolerance, double delta) {
  const double diag = delta / std::sqrt(2.0);
  const Vec2 nudges[] = {Vec2(0, 0),        Vec2(delta, 0),    Vec2(-delta, 0),
                         Vec2(0, delta),    Vec2(0, -delta),   Vec2(diag, diag),
                         Vec2(diag, -diag), Vec2(-diag, diag), Vec2(-diag, -diag)};
  std::vector<std::pair<double, Vec2>> scored;
  for (const Vec2& b : base) {
    for (const Vec2& n : nudges) {
      const Vec2 p = b + n;
      const double d = (p - goal).norm();
      if (d <= tolerance && checker.Inside(p) && checker.PointFree(p)) scored.emplace_back(d, p);
    }
  }
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
    return std::make_tuple(a.first, a.second.x(), a.second.y()) <
           std::make_tuple(b.first, b.second.x(), b.second.y());
  });
  std::vector<Vec2> out;
  out.reserve(scored.size());
  for (const auto& [d, p] : scored) {
    if (out.empty() || out.back() != p) out.push_back(p);
  }
  return out;
}

// Candidate goals within `tolerance` of `goal`, nearest first. The nearest
// point of a reachable region to a point outside it lies on the region's
// boundary, which is made of pieces of obstacle edges and of the map's
// border; on a piece of an edge it is the goal's projection or an end of the
// piece (a corner, or where two edges cross). So the exact candidates are:
// the goal, its projections onto every edge near it, every corner and every
// crossing of a horizontal with a vertical edge near it; each also nudged by
// GoalAccuracy() in the eight directions. Only free points are returned.
std::vector<Vec2> GoalCandidates(const PreparedMap& map, const Vec2& goal, double tolerance) {
  NearEdges edges;
  edges.base.push_back(goal);
  edges.AddBox(MapBounds(map.map()));  // The border.
  const auto* world = std::get_if<RectWorld>(&map.map());
  if (world != nullptr) {
    AddNearObstacles(*world, goal, tolerance, &edges);
  } else {
    AddNearCells(std::get<OccupancyGrid>(map.map()), goal, tolerance, &edges);
  }
  AddProjectionsAndCrossings(goal, /*crossings=*/world != nullptr, &edges);
  return NearestFree(map.checker(), edges.base, goal, tolerance, GoalAccuracy(map));
}

}  // namespace

absl::StatusOr<DpOptions> ResolveDpOptions(const PreparedMap& map, PlannerKind planner,
                                           const DpOptions& given) {
  DpOptions o = given;
  if (o.window < 0 || o.window > kMaxWindow) {
    return absl::InvalidArgumentError(
        absl::StrCat("window must be between 1 and ", kMaxWindow, " (got ", o.window, ")"));
  }
  // The W x W grid is centred on each via point, so W is odd (an even W
  // would silently be W + 1).
  if (o.window % 2 == 0 && o.window != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "window must be odd: the W x W grid is centred on the via point (got ", o.window, ")"));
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
    // The paper's 100 mm on a 13 m plane; grids (inflated or not): one cell.
    o.cell_size = map.grid_resolution() > 0 ? map.grid_resolution() : longer / 130.0;
  }
  if (o.cell_size > longer) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell size ", o.cell_size, " is larger than the map"));
  }
  if (o.max_iterations == 0) o.max_iterations = info.default_max_iterations;
  if (o.tolerance == 0) o.tolerance = longer * 1e-9;
  return o;
}

namespace {

// The request's checks that need no planning: finite values, DP options,
// the start; and whether the goal is inside and free (a goal that is not is
// an error only without a tolerance). nullopt when planning may go on.
std::optional<PlanResult> CheckRequest(const PreparedMap& map, const PlanRequest& req,
                                       DpOptions* dp, bool* goal_inside, bool* goal_free) {
  const CollisionChecker& checker = map.checker();
  if (!IsFinite(req.start)) return Fail(PlanOutcome::kInvalidArgument, "start is not finite");
  if (!IsFinite(req.goal)) return Fail(PlanOutcome::kInvalidArgument, "goal is not finite");
  if (!std::isfinite(req.goal_tolerance) || req.goal_tolerance < 0) {
    return Fail(PlanOutcome::kInvalidArgument, "goal tolerance must be finite and >= 0");
  }
  if (GetPlannerInfo(req.planner).uses_dp_options) {
    auto resolved = ResolveDpOptions(map, req.planner, req.dp);
    if (!resolved.ok()) {
      return Fail(PlanOutcome::kInvalidArgument, std::string(resolved.status().message()));
    }
    *dp = *resolved;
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
  *goal_inside = checker.Inside(req.goal);
  if (!*goal_inside && tol == 0) {
    return Fail(PlanOutcome::kGoalOutsideMap,
                absl::StrCat("goal ", PointText(req.goal), " is outside the map"));
  }
  *goal_free = *goal_inside && checker.PointFree(req.goal);
  if (!*goal_free && tol == 0) {
    return Fail(PlanOutcome::kGoalOccupied,
                absl::StrCat("goal ", PointText(req.goal), " is inside an obstacle"));
  }
  return std::nullopt;
}

// The nearest reachable free point within the tolerance: candidates nearest
// first (GoalCandidates); a candidate that sees one already found
// unreachable is in its component and skipped unplanned. Reachability is
// probed with the skeleton planner, the chosen goal planned with the
// requested one.
PlanOutcome PlanWithinTolerance(const PreparedMap& map, const PlanRequest& req, const DpOptions& dp,
                                bool goal_free, const StopCondition& stop, PlanResult* result) {
  const CollisionChecker& checker = map.checker();
  std::vector<Vec2> unreachable;
  if (goal_free) unreachable.push_back(req.goal);
  constexpr size_t kMaxRepresentatives = 64;
  PlanRequest probe = req;
  probe.planner = PlannerKind::kSkeleton;
  for (const Vec2& g : GoalCandidates(map, req.goal, req.goal_tolerance)) {
    if (StopReason why = stop.Check(); why != StopReason::kNone) return FromStop(why);
    bool same_as_unreachable = false;
    const size_t first =
        unreachable.size() > kMaxRepresentatives ? unreachable.size() - kMaxRepresentatives : 0;
    for (size_t k = first; k < unreachable.size() && !same_as_unreachable; ++k) {
      same_as_unreachable = checker.SegmentFree(g, unreachable[k]);
    }
    if (same_as_unreachable) continue;
    PlanResult attempt;
    attempt.counters = result->counters;
    PlanOutcome o = RunPlanner(map, probe, dp, g, stop, &attempt);
    if (o == PlanOutcome::kOk && req.planner != PlannerKind::kSkeleton) {
      PlanResult planned;
      planned.counters = attempt.counters;
      o = RunPlanner(map, req, dp, g, stop, &planned);
      attempt = std::move(planned);
    }
    if (o == PlanOutcome::kNoPath) {
      result->counters = attempt.counters;
      unreachable.push_back(g);
      continue;
    }
    *result = std::move(attempt);
    result->goal_adjusted = true;
    result->goal_used = g;
    return o;
  }
  return PlanOutcome::kNoPath;
}

// The result's outcome, length and message; no path unless OK.
void Finish(const PlanRequest& req, PlanOutcome outcome, PlanResult* result) {
  result->outcome = outcome;
  switch (outcome) {
    case PlanOutcome::kOk:
      result->length = PathLength(result->path);
      if (result->goal_adjusted) {
        result->message =
            absl::StrCat("goal moved to ", PointText(result->goal_used), " within the tolerance");
      }
      return;
    case PlanOutcome::kNoPath:
      result->message =
          absl::StrCat("no path from ", PointText(req.start), " to ", PointText(req.goal));
      break;
    case PlanOutcome::kGoalOutsideMap:
    case PlanOutcome::kGoalOccupied:
      result->message =
          absl::StrCat("goal ", PointText(req.goal),
                       " is not free and no reachable free point lies within ", req.goal_tolerance);
      break;
    case PlanOutcome::kDeadlineExceeded:
      result->message = "deadline exceeded while planning";
      break;
    case PlanOutcome::kCancelled:
      result->message = "cancelled while planning";
      break;
    default:
      break;
  }
  result->path.clear();
}

}  // namespace

PlanResult Plan(const PreparedMap& map, const PlanRequest& req, const StopCondition& stop) {
  const absl::Time t0 = absl::Now();
  DpOptions dp;
  bool goal_inside = false, goal_free = false;
  if (auto failed = CheckRequest(map, req, &dp, &goal_inside, &goal_free)) return *failed;
  PlanResult result;
  PlanOutcome outcome = PlanOutcome::kNoPath;
  result.goal_used = req.goal;
  if (goal_free) outcome = RunPlanner(map, req, dp, req.goal, stop, &result);
  if (outcome == PlanOutcome::kNoPath && req.goal_tolerance > 0) {
    outcome = PlanWithinTolerance(map, req, dp, goal_free, stop, &result);
    if (outcome == PlanOutcome::kNoPath && !goal_inside) {
      outcome = PlanOutcome::kGoalOutsideMap;
    } else if (outcome == PlanOutcome::kNoPath && !goal_free) {
      outcome = PlanOutcome::kGoalOccupied;
    }
  }
  result.total_us = absl::ToDoubleMicroseconds(absl::Now() - t0);
  Finish(req, outcome, &result);
  return result;
}

}  // namespace dpnav
