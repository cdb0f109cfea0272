#include "server/plan_orders.h"

#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/planning/clearance_dial.h"
#include "core/planning/path_arcs.h"
#include "core/planning/path_clearance.h"
#include "core/planning/path_timing.h"
#include "server/plan_clearance.h"
#include "server/planner_service.h"
#include "server/request_validation.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"
#include "server/waypoint_fields.h"

namespace dpnav::server {
namespace {

void SetPoint(const Vec2& p, v1::Point* out) {
  out->set_x(p.x());
  out->set_y(p.y());
}

void FillTour(const TourResult& r, int64_t queue_us, v1::PlanPathResponse* out) {
  out->set_outcome(ToProtoOutcome(r.outcome));
  out->set_message(EscapeUntrusted(r.message));
  for (const Vec2& p : r.path) SetPoint(p, out->add_path());
  out->set_length(r.length);
  out->set_queue_us(queue_us);
  out->set_plan_us(static_cast<int64_t>(r.total_us));
  out->set_waypoints_reached(r.reached);
  if (!r.pass_points.empty()) SetPoint(r.pass_points.back(), out->mutable_goal_used());
  out->mutable_counters()->set_graph_vertices(r.counters.graph_vertices);
  out->mutable_counters()->set_expanded_nodes(r.counters.expanded_nodes);
  out->mutable_counters()->set_collision_checks(r.counters.collision_checks);
}

// The path's corners as arcs of the turning radius (FitArcs).
grpc::Status FillArcs(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                      const Polyline& path, v1::PlanPathResponse* out) {
  ArcOptions o;
  o.turning_radius = request.turning_radius();
  if (request.has_start_heading()) o.start_heading = request.start_heading();
  if (request.has_goal_heading()) o.goal_heading = request.goal_heading();
  auto arcs = FitArcs(prepared.map(), prepared.checker(), path, o);
  if (!arcs.ok()) return ToGrpcStatus(arcs.status());
  for (const PathArc& a : arcs->arcs) {
    v1::PathArc* p = out->add_arcs();
    SetPoint(a.centre, p->mutable_centre());
    p->set_radius(a.radius);
    p->set_start_angle(a.start_angle);
    p->set_sweep(a.sweep);
    p->set_first_vertex(a.first_vertex);
    p->set_last_vertex(a.last_vertex);
  }
  out->set_driven_length(arcs->length);
  for (int k : arcs->kept_corners) out->add_kept_corners(k);
  out->set_start_heading_honoured(arcs->start_heading_honoured);
  out->set_goal_heading_honoured(arcs->goal_heading_honoured);
  return grpc::Status::OK;
}

// Headings, times, clearance and arcs of the path in `out`.
grpc::Status Annotate(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                      v1::PlanPathResponse* out) {
  Polyline path;
  for (const v1::Point& p : out->path()) path.emplace_back(p.x(), p.y());
  if (path.empty()) return grpc::Status::OK;
  const double goal_heading = request.has_goal_heading() ? request.goal_heading() : std::nan("");
  for (double h : PathHeadings(path, goal_heading)) out->add_headings(h);
  if (request.speed() > 0) {
    auto timing = TimePath(path, request.speed(), request.acceleration());
    if (timing.ok()) {
      for (double t : timing->arrival_s) out->add_arrival_s(t);
      out->set_eta_s(timing->eta_s);
    }
  }
  const PathClearance c = MinClearance(prepared.map(), path);
  out->set_min_clearance(c.clearance);
  SetPoint(c.where, out->mutable_min_clearance_at());
  if (request.turning_radius() > 0) return FillArcs(prepared, request, path, out);
  return grpc::Status::OK;
}

}  // namespace

bool HasOrderFields(const v1::PlanPathRequest& r) {
  return r.waypoints_size() > 0 || r.has_goal_heading() || r.speed() != 0 ||
         r.acceleration() != 0 || r.has_goal_region() || r.turning_radius() != 0 ||
         r.has_start_heading() || r.min_clearance() != 0 || r.clearance_weight() != 0;
}

absl::Status CheckOrderFields(const v1::PlanPathRequest& r) {
  if (static_cast<size_t>(r.waypoints_size()) > kMaxTourWaypoints) {
    return absl::InvalidArgumentError(
        absl::StrCat("at most ", kMaxTourWaypoints, " waypoints (got ", r.waypoints_size(), ")"));
  }
  for (int k = 0; k < r.waypoints_size(); ++k) {
    if (absl::Status s = CheckWaypoint(r.waypoints(k), absl::StrCat("waypoints[", k, "]"));
        !s.ok()) {
      return s;
    }
  }
  if (r.has_goal_region()) {
    if (absl::Status s = CheckWaypoint(r.goal_region(), "goal_region"); !s.ok()) return s;
  }
  if (r.has_goal_heading() && !std::isfinite(r.goal_heading())) {
    return absl::InvalidArgumentError("goal_heading is not finite");
  }
  if (!std::isfinite(r.turning_radius()) || r.turning_radius() < 0) {
    return absl::InvalidArgumentError("turning_radius must be finite and >= 0");
  }
  if (!std::isfinite(r.min_clearance()) || r.min_clearance() < 0) {
    return absl::InvalidArgumentError("min_clearance must be finite and >= 0");
  }
  if (absl::Status s = CheckClearanceWeight(r.clearance_weight()); !s.ok()) return s;
  if (r.min_clearance() != 0 && r.clearance_weight() != 0) {
    return absl::InvalidArgumentError("set min_clearance or clearance_weight, not both");
  }
  if (r.has_start_heading() && !std::isfinite(r.start_heading())) {
    return absl::InvalidArgumentError("start_heading is not finite");
  }
  if (!std::isfinite(r.speed()) || r.speed() < 0) {
    return absl::InvalidArgumentError("speed must be finite and >= 0");
  }
  if (!std::isfinite(r.acceleration()) || r.acceleration() < 0) {
    return absl::InvalidArgumentError("acceleration must be finite and >= 0");
  }
  return absl::OkStatus();
}

TourRequest ToTourRequest(const v1::PlanPathRequest& r) {
  TourRequest t;
  t.start = Vec2(r.start().x(), r.start().y());
  for (const v1::Waypoint& w : r.waypoints()) t.waypoints.push_back(ToDeviationRegion(w));
  if (r.has_goal_region()) t.goal = ToDeviationRegion(r.goal_region());
  t.goal.centre = Vec2(r.goal().x(), r.goal().y());
  t.planner = ToPlanRequest(r.options(), r.start(), r.goal()).planner;
  return t;
}

grpc::Status PlanOrderOnMap(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                            const StopCondition& stop, int64_t queue_us, Metrics* metrics,
                            v1::PlanPathResponse* response) {
  if (request.waypoints_size() == 0 && !request.has_goal_region()) {
    grpc::Status s = request.min_clearance() > 0 || request.clearance_weight() > 0
                         ? PlanClearancePath(prepared, request, stop, queue_us, response)
                         : PlanPathOnMap(prepared, request, stop, queue_us, metrics, response);
    if (s.ok()) s = Annotate(prepared, request, response);
    return s;
  }
  const TourRequest tour = ToTourRequest(request);
  if (request.min_clearance() > 0) response->set_clearance_target(request.min_clearance());
  const TourResult result =
      request.clearance_weight() > 0
          ? PlanWeightedTour(prepared, tour, request.clearance_weight(), stop, response)
      : request.min_clearance() > 0
          ? PlanClearanceTour(prepared, tour, request.min_clearance(), stop, response)
          : PlanTour(prepared, tour, stop);
  if (metrics != nullptr) {
    metrics->RecordPlan(PlannerKindName(tour.planner), PlanOutcomeName(result.outcome),
                        result.total_us * 1e-6);
  }
  if (OutcomeIsRpcError(result.outcome)) return OutcomeRpcStatus(result.outcome, result.message);
  FillTour(result, queue_us, response);
  return Annotate(prepared, request, response);
}

}  // namespace dpnav::server
