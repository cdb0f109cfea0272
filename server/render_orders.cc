#include "server/render_orders.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/planning/clearance_dial.h"
#include "core/planning/path_arcs.h"
#include "core/planning/path_clearance.h"
#include "core/planning/tour.h"
#include "server/waypoint_fields.h"

namespace dpnav::server {
namespace {

bool HasOrder(const v1::RenderPathRequest& r) {
  return r.waypoints_size() > 0 || r.turning_radius() > 0 || r.show_clearance();
}

}  // namespace

absl::Status CheckRenderOrder(const v1::RenderPathRequest& r) {
  if (static_cast<size_t>(r.waypoints_size()) > kMaxTourWaypoints) {
    return absl::InvalidArgumentError(absl::StrCat("at most ", kMaxTourWaypoints, " waypoints"));
  }
  for (int k = 0; k < r.waypoints_size(); ++k) {
    if (absl::Status s = CheckWaypoint(r.waypoints(k), absl::StrCat("waypoints[", k, "]"));
        !s.ok()) {
      return s;
    }
  }
  if (!std::isfinite(r.turning_radius()) || r.turning_radius() < 0) {
    return absl::InvalidArgumentError("turning_radius must be finite and >= 0");
  }
  if ((r.has_start_heading() && !std::isfinite(r.start_heading())) ||
      (r.has_goal_heading() && !std::isfinite(r.goal_heading()))) {
    return absl::InvalidArgumentError("headings must be finite");
  }
  if (!std::isfinite(r.min_clearance()) || r.min_clearance() < 0) {
    return absl::InvalidArgumentError("min_clearance must be finite and >= 0");
  }
  if (absl::Status s = CheckClearanceWeight(r.clearance_weight()); !s.ok()) return s;
  if (r.min_clearance() != 0 && r.clearance_weight() != 0) {
    return absl::InvalidArgumentError("set min_clearance or clearance_weight, not both");
  }
  return absl::OkStatus();
}

absl::Status AddRenderOrder(const PreparedMap& prepared, const v1::RenderPathRequest& r,
                            const StopCondition& stop, RenderInput* input) {
  if (!HasOrder(r)) return absl::OkStatus();
  RenderOrderLayer order;
  for (const v1::Waypoint& w : r.waypoints()) order.waypoints.push_back(ToDeviationRegion(w));
  if (!order.waypoints.empty()) {
    TourRequest tour;
    tour.start = Vec2(r.start().x(), r.start().y());
    tour.goal.centre = Vec2(r.goal().x(), r.goal().y());
    tour.waypoints = order.waypoints;
    const TourResult t = PlanTour(prepared, tour, stop);
    if (t.outcome == PlanOutcome::kDeadlineExceeded || t.outcome == PlanOutcome::kCancelled) {
      return OutcomeToStatus(t.outcome, t.message);
    }
    if (!t.path.empty()) input->paths.push_back({"tour", t.path, "#ff7f00", false});
    input->notes.push_back(
        absl::StrCat("tour: ", t.reached, " of ", order.waypoints.size(), " waypoints reached"));
  }
  const Polyline* path = nullptr;
  for (auto it = input->paths.rbegin(); it != input->paths.rend() && path == nullptr; ++it) {
    if (!it->points.empty()) path = &it->points;
  }
  if (path != nullptr && r.turning_radius() > 0) {
    ArcOptions o;
    o.turning_radius = r.turning_radius();
    if (r.has_start_heading()) o.start_heading = r.start_heading();
    if (r.has_goal_heading()) o.goal_heading = r.goal_heading();
    auto arcs = FitArcs(prepared.map(), prepared.checker(), *path, o);
    if (!arcs.ok()) return arcs.status();
    order.arcs = arcs->arcs;
    order.arcs_start = path->front();
    order.arcs_goal = path->back();
    input->notes.push_back(absl::StrCat("turning radius ", r.turning_radius(), ": driven length ",
                                        arcs->length, ", ", arcs->kept_corners.size(),
                                        " corners kept sharp"));
  }
  if (path != nullptr && r.show_clearance()) {
    const PathClearance c = MinClearance(prepared.map(), *path);
    order.min_clearance_at = c.where;
    order.min_clearance = c.clearance;
    input->notes.push_back(absl::StrCat("min clearance ", c.clearance));
  }
  input->order = std::move(order);
  return absl::OkStatus();
}

}  // namespace dpnav::server
