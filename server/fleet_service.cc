// PlanFleet: the request's checks, the job on a worker, and the reactor
// (PlannerService::PlanFleet, on the planning pool); and ReleasePath's
// reactor (reservations: server/reservations.h).
#include "server/fleet_service.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/fleet/fleet.h"
#include "core/planning/planner.h"
#include "core/planning/status_macros.h"
#include "server/planner_call.h"
#include "server/planner_service.h"
#include "server/request_validation.h"
#include "server/reservations.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"

namespace dpnav::server {
namespace {

absl::Status CheckRobot(const v1::FleetRobot& r, int k) {
  DPNAV_RETURN_IF_ERROR(CheckPoint(r.start(), absl::StrCat("robots[", k, "].start")));
  DPNAV_RETURN_IF_ERROR(CheckPoint(r.goal(), absl::StrCat("robots[", k, "].goal")));
  if (!std::isfinite(r.radius()) || r.radius() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("robots[", k, "].radius must be finite and >= 0 (got ", r.radius(), ")"));
  }
  if (!std::isfinite(r.speed()) || r.speed() < 0 || r.speed() > kFleetMaxSpeed) {
    return absl::InvalidArgumentError(absl::StrCat("robots[", k,
                                                   "].speed must be 0 (= 1) or in (0, ",
                                                   kFleetMaxSpeed, "] (got ", r.speed(), ")"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status CheckPlanFleet(const v1::PlanFleetRequest& r) {
  DPNAV_RETURN_IF_ERROR(CheckMapId(r.map_id()));
  if (r.robots_size() == 0) return absl::InvalidArgumentError("robots: none given");
  if (static_cast<size_t>(r.robots_size()) > kFleetMaxRobots) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "a fleet of ", r.robots_size(), " robots exceeds the limit of ", kFleetMaxRobots));
  }
  absl::flat_hash_set<int64_t> ids;
  absl::flat_hash_set<double> radii;
  for (int k = 0; k < r.robots_size(); ++k) {
    DPNAV_RETURN_IF_ERROR(CheckRobot(r.robots(k), k));
    if (!ids.insert(r.robots(k).id()).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("robots[", k, "].id ", r.robots(k).id(), " given twice"));
    }
    radii.insert(r.robots(k).radius());
  }
  if (!std::isfinite(r.time_limit_s()) || r.time_limit_s() < 0 ||
      r.time_limit_s() > kFleetMaxTimeLimitS) {
    return absl::InvalidArgumentError(
        absl::StrCat("time_limit_s must be 0 (= ", kFleetDefaultTimeLimitS, ") or in (0, ",
                     kFleetMaxTimeLimitS, "] (got ", r.time_limit_s(), ")"));
  }
  if (r.lower_bound() && radii.size() > kFleetMaxLowerBoundRadii) {
    return absl::InvalidArgumentError(absl::StrCat(
        "lower_bound: ", radii.size(), " distinct radii, at most ", kFleetMaxLowerBoundRadii));
  }
  return absl::OkStatus();
}

namespace {

// When planning stops: the time limit, or shortly before the call's deadline
// so that the answer (the best plan by then) still reaches the client.
absl::Time PlanningDeadline(const v1::PlanFleetRequest& request, absl::Time call_deadline) {
  const absl::Time now = absl::Now();
  const double limit_s =
      request.time_limit_s() > 0 ? request.time_limit_s() : kFleetDefaultTimeLimitS;
  absl::Time until = now + absl::Seconds(limit_s);
  if (call_deadline != absl::InfiniteFuture()) {
    const absl::Duration left = std::max(call_deadline - now, absl::ZeroDuration());
    const absl::Duration margin = std::min(left / 10, absl::Milliseconds(250));
    until = std::min(until, call_deadline - margin);
  }
  return until;
}

std::vector<FleetRobot> CoreRobots(const v1::PlanFleetRequest& request) {
  std::vector<FleetRobot> robots;
  robots.reserve(request.robots_size());
  for (const v1::FleetRobot& r : request.robots()) {
    robots.push_back({r.id(), Vec2(r.start().x(), r.start().y()), Vec2(r.goal().x(), r.goal().y()),
                      r.radius(), r.speed() > 0 ? r.speed() : 1.0});
  }
  return robots;
}

// The sum of the robots' single-robot optimal travel times (the exact
// visibility planner on the map grown by each radius), or -1 when a robot has
// no path alone or a map cannot be had.
absl::StatusOr<double> AloneLowerBound(MapRegistry& registry, const std::string& map_id,
                                       const std::vector<FleetRobot>& robots,
                                       const StopCondition& stop) {
  std::map<double, std::shared_ptr<const PreparedMap>> by_radius;
  double sum = 0;
  for (const FleetRobot& r : robots) {
    auto it = by_radius.find(r.radius);
    if (it == by_radius.end()) {
      auto prepared = registry.Acquire(map_id, r.radius, stop);
      if (!prepared.ok()) return prepared.status();
      it = by_radius.emplace(r.radius, *std::move(prepared)).first;
    }
    PlanRequest req;
    req.start = r.start;
    req.goal = r.goal;
    req.planner = PlannerKind::kVisibility;
    const PlanResult res = Plan(*it->second, req, stop);
    if (res.outcome == PlanOutcome::kDeadlineExceeded || res.outcome == PlanOutcome::kCancelled) {
      return absl::DeadlineExceededError("lower bound: stopped");
    }
    if (!res.ok()) return -1.0;
    sum += res.length / r.speed;
  }
  return sum;
}

void FillResponse(const FleetResult& result, v1::PlanFleetResponse* response) {
  for (const RobotPlan& p : result.robots) {
    v1::FleetRobotPlan* out = response->add_robots();
    out->set_id(p.id);
    out->set_outcome(ToProtoFleetOutcome(p.outcome));
    out->set_message(EscapeUntrusted(p.message));
    for (const TimedPoint& q : p.path) {
      v1::TimedPoint* t = out->add_path();
      t->set_x(q.p.x());
      t->set_y(q.p.y());
      t->set_t(q.t);
    }
    out->set_arrival_s(p.outcome == RobotOutcome::kOk ? p.arrival : 0);
  }
  response->set_solved(result.solved);
  response->set_solved_robots(result.solved_robots);
  response->set_sum_of_costs_s(result.sum_of_costs);
  response->set_makespan_s(result.makespan);
  response->set_first_solution_ms(result.first_solution_ms);
  response->set_roadmap_ms(result.roadmap_ms);
  response->set_orders_tried(result.orders_tried);
  response->set_message(EscapeUntrusted(result.message));
}

}  // namespace

grpc::Status PlanFleetJob(MapRegistry& registry, Metrics* metrics,
                          const v1::PlanFleetRequest& request, const StopCondition& call,
                          absl::Time arrival, v1::PlanFleetResponse* response) {
  const absl::Time started = absl::Now();
  if (metrics != nullptr) metrics->RecordQueueWait(absl::ToDoubleSeconds(started - arrival));
  response->set_queue_us(absl::ToInt64Microseconds(started - arrival));
  // The map as registered, not grown: PlanFleet grows it by each radius.
  auto prepared = registry.Acquire(request.map_id(), 0.0, call);
  if (!prepared.ok()) return ToGrpcStatus(prepared.status());
  const std::vector<FleetRobot> robots = CoreRobots(request);
  const StopCondition stop(PlanningDeadline(request, call.deadline()),
                           [&call] { return call.Check() == StopReason::kCancelled; });

  FleetOptions options;
  options.seed = request.seed() == 0 ? 1 : request.seed();
  options.max_orders = static_cast<int>(std::min<uint32_t>(request.max_orders(), 1u << 30));
  options.given_order_first = request.given_order_first();
  const FleetResult result = PlanFleet((*prepared)->map(), robots, options, stop);
  if (call.Check() == StopReason::kCancelled) {
    return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
  }
  FillResponse(result, response);
  response->set_lower_bound_s(-1);
  if (request.lower_bound()) {
    // A lower bound the deadline cut short is left out; the plan still counts.
    absl::StatusOr<double> lb = AloneLowerBound(registry, request.map_id(), robots, call);
    if (call.Check() == StopReason::kCancelled) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
    }
    if (lb.ok()) {
      response->set_lower_bound_s(*lb);
    } else {
      response->set_message(
          absl::StrCat(response->message(), response->message().empty() ? "" : "; ",
                       "lower bound not computed: ", EscapeUntrusted(lb.status().message())));
    }
  }
  const double seconds = absl::ToDoubleSeconds(absl::Now() - started);
  response->set_plan_us(static_cast<int64_t>(seconds * 1e6));
  if (metrics != nullptr) {
    metrics->RecordPlan("fleet", result.solved ? "OK" : "UNSOLVED", seconds);
  }
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* PlannerService::PlanFleet(grpc::CallbackServerContext* ctx,
                                                    const v1::PlanFleetRequest* request,
                                                    v1::PlanFleetResponse* response) {
  auto* call = new Call(this, "PlanFleet", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/false);
  if (s.ok()) s = ToGrpcStatus(CheckPlanFleet(*request));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.plan_pool, call, [this, call, request, response] {
    const StopCondition stop = call->Stop();
    call->Reply(
        PlanFleetJob(*deps_.registry, deps_.metrics, *request, stop, call->arrival(), response));
  });
  return call;
}

grpc::ServerUnaryReactor* PlannerService::ReleasePath(grpc::CallbackServerContext* ctx,
                                                      const v1::ReleasePathRequest* request,
                                                      v1::ReleasePathResponse*) {
  auto* call = new Call(this, "ReleasePath", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/true);
  if (s.ok()) s = ToGrpcStatus(CheckMapId(request->map_id()));
  if (s.ok() && (request->reservation_id().empty() || request->reservation_id().size() > 64)) {
    s = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                     "reservation_id must be 1 to 64 bytes (as PlanPath answered it)");
  }
  if (s.ok()) {
    s = ToGrpcStatus(
        reservations_->Release(request->map_id(), request->reservation_id(), NowUnixMs()));
  }
  call->Reply(s);
  return call;
}

}  // namespace dpnav::server
