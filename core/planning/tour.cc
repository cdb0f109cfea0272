// The joint tour search. The tour's regions R_0 .. R_{m-1} (the waypoints,
// then the goal) are visited in order; a search state is (layer L, node): L
// regions passed, standing at a node. Nodes are the map's convex corners (the
// corner visibility graph), the start, and candidate points of each region
// (its centre and kBoundarySamples points on its boundary). Every segment a
// state leaves by may pass further regions on the way (closed-form
// segment/ellipse tests, in order along the segment), so paths that cross a
// region straight need no candidate, and a corner inside a region passes it.
// A* over the layered graph (edges from and to the start and the candidates
// tested lazily, when popped, as the visibility graph's own search does)
// finds the shortest tour through the sampled candidates; a local continuous
// refinement then moves each boundary pass-through point along its boundary
// and drops vertices that are no longer needed, keeping the regions passed in
// order. Shortest paths bend only at corners or on a region's boundary, so the
// only error left is that of the refinement's local optimum.
#include "core/planning/tour.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/planning/internal/tour_geometry.h"
#include "core/planning/internal/tour_search.h"
#include "core/planning/planner.h"

namespace dpnav {
namespace {

using planning_internal::SegmentInRegion;

std::string PointText(const Vec2& p) { return absl::StrCat("(", p.x(), ", ", p.y(), ")"); }

TourResult Fail(PlanOutcome outcome, std::string message) {
  TourResult r;
  r.outcome = outcome;
  r.message = std::move(message);
  return r;
}

absl::Status CheckRegion(const DeviationRegion& r, absl::string_view what) {
  if (!IsFinite(r.centre) || !std::isfinite(r.rx) || !std::isfinite(r.ry)) {
    return absl::InvalidArgumentError(absl::StrCat(what, " is not finite"));
  }
  if (r.rx < 0 || r.ry < 0) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": a deviation must be >= 0"));
  }
  if ((r.rx == 0) != (r.ry == 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": both semi-axes of a deviation must be 0 or both > 0"));
  }
  return absl::OkStatus();
}

absl::Status CheckRequest(const TourRequest& req) {
  if (!IsFinite(req.start)) return absl::InvalidArgumentError("start is not finite");
  if (req.waypoints.size() > kMaxTourWaypoints) {
    return absl::InvalidArgumentError(
        absl::StrCat("at most ", kMaxTourWaypoints, " waypoints (got ", req.waypoints.size(), ")"));
  }
  for (size_t k = 0; k < req.waypoints.size(); ++k) {
    if (absl::Status s = CheckRegion(req.waypoints[k], absl::StrCat("waypoint ", k)); !s.ok()) {
      return s;
    }
  }
  return CheckRegion(req.goal, "goal");
}

// The free points of a region nearest its centre first: the centre, then the
// boundary samples (a point region: the point, when free).
std::vector<Vec2> FreeRegionPoints(const CollisionChecker& checker, const DeviationRegion& r) {
  std::vector<Vec2> out;
  for (const Vec2& p : planning_internal::RegionCandidates(r)) {
    if (checker.Inside(p) && checker.PointFree(p)) out.push_back(p);
  }
  return out;
}

// The stitched baseline: each leg planned alone by `req.planner`, through the
// free point of each region nearest its centre.
TourResult PlanStitched(const PreparedMap& map, const TourRequest& req,
                        const std::vector<DeviationRegion>& regions, const StopCondition& stop) {
  TourResult out;
  out.outcome = PlanOutcome::kOk;
  out.path = {req.start};
  Vec2 at = req.start;
  for (size_t k = 0; k < regions.size(); ++k) {
    const std::vector<Vec2> points = FreeRegionPoints(map.checker(), regions[k]);
    PlanResult leg;
    leg.outcome = PlanOutcome::kNoPath;
    leg.message = "no sampled point of it is free";
    for (const Vec2& p : points) {
      PlanRequest pr;
      pr.start = at;
      pr.goal = p;
      pr.planner = req.planner;
      leg = Plan(map, pr, stop);
      if (leg.outcome != PlanOutcome::kNoPath) break;
    }
    if (!leg.ok()) {
      out.outcome = leg.outcome == PlanOutcome::kGoalOccupied ? PlanOutcome::kNoPath : leg.outcome;
      out.message = absl::StrCat("region ", k, " cannot be reached: ", leg.message);
      break;
    }
    out.path.insert(out.path.end(), leg.path.begin() + 1, leg.path.end());
    out.pass_points.push_back(leg.path.back());
    at = leg.path.back();
    if (k + 1 < regions.size()) out.reached = static_cast<int>(k + 1);
  }
  return out;
}

}  // namespace

int RegionsPassedInOrder(const Polyline& path, const std::vector<DeviationRegion>& regions,
                         std::vector<Vec2>* pass_points) {
  if (pass_points != nullptr) pass_points->clear();
  size_t k = 0;
  if (path.empty()) return 0;
  const size_t segments = path.size() == 1 ? 1 : path.size() - 1;
  for (size_t i = 0; i < segments && k < regions.size(); ++i) {
    const Vec2& a = path[i];
    const Vec2& b = path.size() == 1 ? path[0] : path[i + 1];
    double t = 0;
    while (k < regions.size()) {
      const auto in = SegmentInRegion(a, b, regions[k]);
      if (!in.has_value() || in->second < t) break;
      t = std::max(t, in->first);
      if (pass_points != nullptr) pass_points->push_back(a + t * (b - a));
      ++k;
    }
  }
  return static_cast<int>(k);
}

TourResult PlanTour(const PreparedMap& map, const TourRequest& req, const StopCondition& stop) {
  const absl::Time t0 = absl::Now();
  if (absl::Status s = CheckRequest(req); !s.ok()) {
    return Fail(PlanOutcome::kInvalidArgument, std::string(s.message()));
  }
  const CollisionChecker& checker = map.checker();
  if (!checker.Inside(req.start)) {
    return Fail(PlanOutcome::kStartOutsideMap,
                absl::StrCat("start ", PointText(req.start), " is outside the map"));
  }
  if (!checker.PointFree(req.start)) {
    return Fail(PlanOutcome::kStartOccupied,
                absl::StrCat("start ", PointText(req.start), " is inside an obstacle"));
  }
  std::vector<DeviationRegion> regions = req.waypoints;
  regions.push_back(req.goal);
  TourResult out;
  const bool joint = req.planner == PlannerKind::kDpPlus || req.planner == PlannerKind::kVisibility;
  const VisibilityGraph* graph = nullptr;
  if (joint) {
    auto refinement = map.refinement_visibility(stop);
    if (refinement.ok() && *refinement != nullptr) {
      graph = *refinement;
    } else if (refinement.ok()) {
      auto full = map.visibility(stop);
      if (full.ok()) graph = *full;
      if (!full.ok() && absl::IsResourceExhausted(full.status())) {
        return Fail(PlanOutcome::kPlannerUnavailable, std::string(full.status().message()));
      }
    }
    if (graph == nullptr) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        return Fail(why == StopReason::kCancelled ? PlanOutcome::kCancelled
                                                  : PlanOutcome::kDeadlineExceeded,
                    "stopped while building the corner graph");
      }
    }
  }
  if (graph != nullptr) {
    out = planning_internal::SearchTour(*graph, checker, req.start, regions, stop);
  } else {
    out = PlanStitched(map, req, regions, stop);
    out.stitched = joint;
  }
  out.length = PathLength(out.path);
  if (out.ok()) {
    out.reached = static_cast<int>(req.waypoints.size());
  } else if (out.outcome == PlanOutcome::kNoPath && out.message.empty()) {
    out.message = absl::StrCat("waypoint ", out.reached, " cannot be reached in order");
  }
  out.total_us = absl::ToDoubleMicroseconds(absl::Now() - t0);
  return out;
}

}  // namespace dpnav
