#include "server/reservations.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/fleet/reserve.h"
#include "core/planning/status_macros.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"

namespace dpnav::server {

int64_t NowUnixMs() { return absl::ToUnixMillis(absl::Now()); }

ReservationBook::ReservationBook()
    : salt_(std::random_device{}() ^ (uint64_t{std::random_device{}()} << 32)) {}

void ReservationBook::ExpireLocked(MapBook& book, int64_t now_ms) {
  const size_t before = book.live.size();
  std::erase_if(book.live, [now_ms](const Reservation& r) { return r.expires_unix_ms <= now_ms; });
  total_ -= before - book.live.size();
}

ReservationBook::Snapshot ReservationBook::Live(const std::string& map_id, int64_t now_ms) {
  absl::MutexLock lock(&mu_);
  auto it = maps_.find(map_id);
  if (it == maps_.end()) return {};
  ExpireLocked(it->second, now_ms);
  return {it->second.live, it->second.additions};
}

absl::StatusOr<std::string> ReservationBook::Add(const std::string& map_id, Reservation r,
                                                 uint64_t additions, int64_t now_ms) {
  absl::MutexLock lock(&mu_);
  MapBook& book = maps_[map_id];
  ExpireLocked(book, now_ms);
  if (book.additions != additions) {
    return absl::AbortedError("another reservation was added to the map meanwhile");
  }
  if (book.live.size() >= kMaxReservationsPerMap) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the map has ", book.live.size(), " reservations, the limit"));
  }
  if (total_ >= kMaxReservationsTotal) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the server holds ", total_, " reservations, the limit"));
  }
  r.id = absl::StrFormat("rsv-%016x-%d", salt_, next_id_++);
  std::string id = r.id;
  book.live.push_back(std::move(r));
  ++book.additions;
  ++total_;
  return id;
}

absl::Status ReservationBook::Release(const std::string& map_id, const std::string& id,
                                      int64_t now_ms) {
  absl::MutexLock lock(&mu_);
  auto it = maps_.find(map_id);
  if (it != maps_.end()) {
    ExpireLocked(it->second, now_ms);
    auto& live = it->second.live;
    auto r =
        std::find_if(live.begin(), live.end(), [&](const Reservation& x) { return x.id == id; });
    if (r != live.end()) {
      live.erase(r);
      --total_;
      return absl::OkStatus();
    }
  }
  return absl::NotFoundError(absl::StrCat("no live reservation '", id, "' on map '", map_id,
                                          "' (released, expired or never made here)"));
}

size_t ReservationBook::size() const {
  absl::MutexLock lock(&mu_);
  return total_;
}

absl::Status CheckReserve(const v1::PlanPathRequest& r, int64_t now_ms) {
  const v1::Reserve& v = r.reserve();
  if (!std::isfinite(v.radius()) || v.radius() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("reserve.radius must be finite and >= 0 (got ", v.radius(), ")"));
  }
  if (!std::isfinite(v.speed()) || v.speed() < 0 || v.speed() > 1e9) {
    return absl::InvalidArgumentError(
        absl::StrCat("reserve.speed must be 0 (= 1) or in (0, 1e9] (got ", v.speed(), ")"));
  }
  if (!std::isfinite(v.hold_s()) || v.hold_s() < 0 || v.hold_s() > kMaxHoldS) {
    return absl::InvalidArgumentError(absl::StrCat("reserve.hold_s must be 0 (= ", kDefaultHoldS,
                                                   ") or in (0, ", kMaxHoldS, "] (got ", v.hold_s(),
                                                   ")"));
  }
  if (v.depart_unix_ms() != 0 && (v.depart_unix_ms() < now_ms - kMaxDepartPastMs ||
                                  v.depart_unix_ms() > now_ms + kMaxDepartAheadMs)) {
    return absl::InvalidArgumentError(absl::StrCat("reserve.depart_unix_ms ", v.depart_unix_ms(),
                                                   " is more than ", kMaxDepartPastMs / 1000,
                                                   " s before or ", kMaxDepartAheadMs / 3600000,
                                                   " h after the server's clock (", now_ms, ")"));
  }
  if (r.waypoints_size() > 0 || r.has_goal_heading() || r.speed() != 0 || r.acceleration() != 0 ||
      r.has_goal_region() || r.turning_radius() != 0 || r.has_start_heading() ||
      r.min_clearance() != 0 || r.clearance_weight() != 0) {
    return absl::InvalidArgumentError(
        "reserve plans a path from start to goal: no waypoints, headings, goal region, speed, "
        "acceleration, turning radius, min_clearance or clearance_weight (reserve.speed is the "
        "robot's)");
  }
  return absl::OkStatus();
}

namespace {

// The live reservations on the clock of a departure at `depart_ms`.
std::vector<ReservedPath> OnClockOf(const std::vector<Reservation>& live, int64_t depart_ms) {
  std::vector<ReservedPath> out;
  out.reserve(live.size());
  for (const Reservation& r : live) {
    const double dt = static_cast<double>(r.depart_unix_ms - depart_ms) / 1e3;
    ReservedPath p{r.path, r.radius};
    for (TimedPoint& q : p.path) q.t += dt;
    out.push_back(std::move(p));
  }
  return out;
}

PlanOutcome ClosestPlanOutcome(RobotOutcome o) {
  switch (o) {
    case RobotOutcome::kOk:
      return PlanOutcome::kOk;
    case RobotOutcome::kStartOutsideMap:
      return PlanOutcome::kStartOutsideMap;
    case RobotOutcome::kGoalOutsideMap:
      return PlanOutcome::kGoalOutsideMap;
    case RobotOutcome::kStartOccupied:
      return PlanOutcome::kStartOccupied;
    case RobotOutcome::kGoalOccupied:
      return PlanOutcome::kGoalOccupied;
    case RobotOutcome::kDeadlineExceeded:
      return PlanOutcome::kDeadlineExceeded;
    case RobotOutcome::kCancelled:
      return PlanOutcome::kCancelled;
    case RobotOutcome::kInvalidArgument:
      return PlanOutcome::kInvalidArgument;
    default:
      return PlanOutcome::kNoPath;
  }
}

void FillPath(const AroundReservedResult& r, v1::PlanPathResponse* response) {
  double length = 0;
  for (size_t k = 0; k < r.path.size(); ++k) {
    const TimedPoint& q = r.path[k];
    v1::TimedPoint* t = response->add_timed_path();
    t->set_x(q.p.x());
    t->set_y(q.p.y());
    t->set_t(q.t);
    if (k > 0 && q.p == r.path[k - 1].p) continue;  // A wait.
    if (k > 0) length += (q.p - r.path[k - 1].p).norm();
    v1::Point* p = response->add_path();
    p->set_x(q.p.x());
    p->set_y(q.p.y());
  }
  response->set_length(length);
}

}  // namespace

grpc::Status ReservePathJob(ReservationBook& book, MapRegistry& registry, Metrics* metrics,
                            const v1::PlanPathRequest& request, const StopCondition& stop,
                            absl::Time arrival, v1::PlanPathResponse* response) {
  const absl::Time started = absl::Now();
  response->set_queue_us(absl::ToInt64Microseconds(started - arrival));
  if (metrics != nullptr) metrics->RecordQueueWait(absl::ToDoubleSeconds(started - arrival));
  auto prepared = registry.Acquire(request.map_id(), 0.0, stop);  // The map as registered.
  if (!prepared.ok()) return ToGrpcStatus(prepared.status());
  const v1::Reserve& v = request.reserve();
  const int64_t depart = v.depart_unix_ms() != 0 ? v.depart_unix_ms() : absl::ToUnixMillis(arrival);
  const FleetRobot robot{0, Vec2(request.start().x(), request.start().y()),
                         Vec2(request.goal().x(), request.goal().y()), v.radius(),
                         v.speed() > 0 ? v.speed() : 1.0};
  const double hold_s = v.hold_s() > 0 ? v.hold_s() : kDefaultHoldS;
  for (int attempt = 0; attempt < kReserveAttempts; ++attempt) {
    ReservationBook::Snapshot snap = book.Live(request.map_id(), NowUnixMs());
    const AroundReservedResult r = PlanAroundReserved(
        (*prepared)->map(), robot, 0, OnClockOf(snap.live, depart), FleetOptions(), stop);
    if (r.outcome == RobotOutcome::kDeadlineExceeded || r.outcome == RobotOutcome::kCancelled) {
      return OutcomeRpcStatus(ClosestPlanOutcome(r.outcome), r.message);
    }
    response->set_outcome(ToProtoOutcome(ClosestPlanOutcome(r.outcome)));
    response->set_reserve_outcome(ToProtoFleetOutcome(r.outcome));
    response->set_message(EscapeUntrusted(r.message));
    response->set_depart_unix_ms(depart);
    if (r.outcome != RobotOutcome::kOk) break;
    Reservation res;
    res.radius = robot.radius;
    res.speed = robot.speed;
    res.depart_unix_ms = depart;
    res.path = r.path;
    res.expires_unix_ms = depart + static_cast<int64_t>(std::ceil((r.arrival + hold_s) * 1e3));
    absl::StatusOr<std::string> id =
        book.Add(request.map_id(), std::move(res), snap.additions, NowUnixMs());
    if (absl::IsAborted(id.status())) continue;
    if (!id.ok()) return ToGrpcStatus(id.status());
    FillPath(r, response);
    response->set_reservation_id(*id);
    response->set_reservation_expires_unix_ms(
        depart + static_cast<int64_t>(std::ceil((r.arrival + hold_s) * 1e3)));
    response->set_eta_s(r.arrival);
    break;
  }
  const double seconds = absl::ToDoubleSeconds(absl::Now() - started);
  response->set_plan_us(static_cast<int64_t>(seconds * 1e6));
  if (response->reservation_id().empty() && response->reserve_outcome() == v1::FLEET_OUTCOME_OK) {
    return grpc::Status(grpc::StatusCode::ABORTED,
                        absl::StrCat("other reservations on the map outdated the plan ",
                                     kReserveAttempts, " times; retry"));
  }
  if (metrics != nullptr) {
    metrics->RecordPlan("reserve", ProtoOutcomeName(response->outcome()), seconds);
  }
  return grpc::Status::OK;
}

absl::StatusOr<std::vector<std::string>> BrokenReservations(ReservationBook& book,
                                                            MapRegistry& registry,
                                                            const std::string& map_id,
                                                            const std::string& new_id,
                                                            const StopCondition& stop) {
  std::vector<std::string> broken;
  std::map<double, std::shared_ptr<const PreparedMap>> by_radius;
  for (const Reservation& r : book.Live(map_id, NowUnixMs()).live) {
    auto it = by_radius.find(r.radius);
    if (it == by_radius.end()) {
      auto prepared = registry.Acquire(new_id, r.radius, stop);
      if (!prepared.ok()) return prepared.status();
      it = by_radius.emplace(r.radius, *std::move(prepared)).first;
    }
    const CollisionChecker& checker = it->second->checker();
    bool free = checker.PointFree(r.path.front().p);
    for (size_t k = 1; free && k < r.path.size(); ++k) {
      free = checker.SegmentFree(r.path[k - 1].p, r.path[k].p);
    }
    if (!free) broken.push_back(r.id);
  }
  return broken;
}

}  // namespace dpnav::server
