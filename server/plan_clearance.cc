#include "server/plan_clearance.h"

#include <string>
#include <utility>

#include "core/planning/clearance_dial.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/clearance_tour.h"
#include "server/request_validation.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"

namespace dpnav::server {
namespace {

void SetPoint(const Vec2& p, v1::Point* out) {
  out->set_x(p.x());
  out->set_y(p.y());
}

void AddPassage(const ClearancePassage& p, v1::PlanPathResponse* out) {
  v1::ClearancePassage* q = out->add_clearance_fallbacks();
  q->set_first_vertex(p.first_vertex);
  q->set_last_vertex(p.last_vertex);
  SetPoint(p.from, q->mutable_from());
  SetPoint(p.to, q->mutable_to());
  q->set_clearance(p.clearance);
}

absl::StatusOr<std::shared_ptr<const PreparedMap>> Grown(const PreparedMap& prepared, double c,
                                                         const StopCondition& stop) {
  auto map = ClearanceMap(prepared.map(), c);
  if (!map.ok()) return map.status();
  return PreparedMap::Create(*map, {}, stop);
}

absl::StatusOr<ClearanceWeightResult> PlanEitherWay(const PreparedMap& prepared,
                                                    const v1::PlanPathRequest& request,
                                                    const StopCondition& stop) {
  const PlanRequest plan = ToPlanRequest(request.options(), request.start(), request.goal());
  if (request.clearance_weight() > 0) {
    return PlanWithClearanceWeight(prepared, plan, request.clearance_weight(), stop);
  }
  const double c = request.min_clearance();
  auto grown = Grown(prepared, c, stop);
  if (!grown.ok()) return grown.status();
  auto r = PlanWithClearance(prepared, **grown, plan, c, stop);
  if (!r.ok()) return r.status();
  return ClearanceWeightResult{*std::move(r), c};
}

// A tour that could not be planned for `status`: its outcome (stopped, bad
// input, else the grown map could not be prepared: PLANNER_UNAVAILABLE).
TourResult FailedTour(const absl::Status& status) {
  TourResult r;
  r.outcome = absl::IsDeadlineExceeded(status)  ? PlanOutcome::kDeadlineExceeded
              : absl::IsCancelled(status)       ? PlanOutcome::kCancelled
              : absl::IsInvalidArgument(status) ? PlanOutcome::kInvalidArgument
                                                : PlanOutcome::kPlannerUnavailable;
  r.message = std::string(status.message());
  return r;
}

}  // namespace

grpc::Status PlanClearancePath(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                               const StopCondition& stop, int64_t queue_us,
                               v1::PlanPathResponse* out) {
  auto either = PlanEitherWay(prepared, request, stop);
  if (!either.ok()) return ToGrpcStatus(either.status());
  const ClearancePlanResult* r = &either->plan;
  out->set_clearance_target(either->clearance_target);
  const PlanResult& p = r->result;
  if (OutcomeIsRpcError(p.outcome)) return OutcomeRpcStatus(p.outcome, p.message);
  out->set_outcome(ToProtoOutcome(p.outcome));
  out->set_message(EscapeUntrusted(p.message));
  for (const Vec2& v : p.path) SetPoint(v, out->add_path());
  out->set_length(p.length);
  out->set_goal_adjusted(p.goal_adjusted);
  SetPoint(p.goal_used, out->mutable_goal_used());
  out->set_queue_us(queue_us);
  out->set_plan_us(static_cast<int64_t>(p.total_us));
  for (const ClearancePassage& f : r->fallbacks) AddPassage(f, out);
  return grpc::Status::OK;
}

TourResult PlanClearanceTour(const PreparedMap& prepared, const TourRequest& tour, double c,
                             const StopCondition& stop, v1::PlanPathResponse* out) {
  auto grown = Grown(prepared, c, stop);
  absl::StatusOr<ClearanceTourResult> r =
      grown.ok() ? PlanTourWithClearance(prepared, **grown, tour, c, stop)
                 : absl::StatusOr<ClearanceTourResult>(grown.status());
  if (!r.ok()) return FailedTour(r.status());
  for (const ClearancePassage& f : r->fallbacks) AddPassage(f, out);
  return std::move(r->tour);
}

TourResult PlanWeightedTour(const PreparedMap& prepared, const TourRequest& tour, double weight,
                            const StopCondition& stop, v1::PlanPathResponse* out) {
  TourRequest skeleton = tour;
  skeleton.planner = PlannerKind::kSkeleton;
  TourResult widest = PlanTour(prepared, skeleton, stop);
  if (!widest.ok()) return widest;
  const double c = weight * RouteClearance(prepared.map(), widest.path);
  out->set_clearance_target(c);
  if (c > 0 && weight < 1) return PlanClearanceTour(prepared, tour, c, stop, out);
  if (c > 0) AddPassage(WholePathPassage(prepared.map(), widest.path), out);
  return c > 0 ? widest : PlanTour(prepared, tour, stop);
}

}  // namespace dpnav::server
