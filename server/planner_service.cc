#include "server/planner_service.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/planning/planner.h"
#include "google/protobuf/arena.h"
#include "grpcpp/support/message_allocator.h"
#include "server/map_updates.h"
#include "server/plan_orders.h"
#include "server/planner_call.h"
#include "server/render_handler.h"
#include "server/request_validation.h"
#include "server/reservations.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"
#include "spdlog/spdlog.h"

namespace dpnav::server {

// A call's request and response on one protobuf Arena whose first block is
// part of the holder: the sub-messages (points, options, the path's points)
// cost no allocation of their own, and everything goes in one delete.
template <typename Request, typename Response>
class PlannerService::ArenaAllocator final : public grpc::MessageAllocator<Request, Response> {
 public:
  grpc::MessageHolder<Request, Response>* AllocateMessages() override { return new Holder; }

 private:
  class Holder final : public grpc::MessageHolder<Request, Response> {
   public:
    Holder() : arena_(block_, sizeof block_) {
      this->set_request(google::protobuf::Arena::CreateMessage<Request>(&arena_));
      this->set_response(google::protobuf::Arena::CreateMessage<Response>(&arena_));
    }
    void Release() override { delete this; }

   private:
    // A PlanPath request with its options and a reply of a few dozen points
    // fit; larger ones make the arena take more blocks.
    alignas(16) char block_[4096];
    google::protobuf::Arena arena_;  // After block_: built on it.
  };
};

namespace {

void SetPoint(const Vec2& p, v1::Point* out) {
  out->set_x(p.x());
  out->set_y(p.y());
}

std::string PointText(const v1::Point& p) { return absl::StrCat("(", p.x(), ", ", p.y(), ")"); }

void FillResult(const PlanResult& r, int64_t queue_us, v1::PlanPathResponse* out) {
  out->set_outcome(ToProtoOutcome(r.outcome));
  out->set_message(EscapeUntrusted(r.message));
  out->mutable_path()->Reserve(static_cast<int>(r.path.size()));
  for (const Vec2& p : r.path) SetPoint(p, out->add_path());
  out->set_length(r.length);
  out->set_initial_length(r.initial_length);
  out->set_goal_adjusted(r.goal_adjusted);
  SetPoint(r.goal_used, out->mutable_goal_used());
  out->set_queue_us(queue_us);
  out->set_plan_us(static_cast<int64_t>(r.total_us));
  v1::PlanCounters* c = out->mutable_counters();
  c->set_graph_vertices(r.counters.graph_vertices);
  c->set_graph_arcs(r.counters.graph_arcs);
  c->set_expanded_nodes(r.counters.expanded_nodes);
  c->set_dp_iterations(r.counters.dp_iterations);
  c->set_collision_checks(r.counters.collision_checks);
}

grpc::Status StopStatus(StopReason reason, absl::string_view when) {
  if (reason == StopReason::kCancelled) {
    return grpc::Status(grpc::StatusCode::CANCELLED, absl::StrCat("cancelled ", when));
  }
  return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                      absl::StrCat("deadline exceeded ", when));
}

}  // namespace

void ToProtoInfo(const MapSummary& s, v1::MapInfo* info) {
  info->set_map_id(s.id);
  info->set_name(s.name);
  info->set_kind(s.kind);
  info->set_map_kind(ToProtoMapKind(s.source));
  info->set_min_x(s.bounds.min.x());
  info->set_min_y(s.bounds.min.y());
  info->set_max_x(s.bounds.max.x());
  info->set_max_y(s.bounds.max.y());
  EncodeOptions(s.options, info->mutable_options());
  info->set_raster_width(static_cast<uint32_t>(s.stats.raster_width));
  info->set_raster_height(static_cast<uint32_t>(s.stats.raster_height));
  info->set_skeleton_vertices(s.stats.skeleton_vertices);
  info->set_skeleton_arcs(s.stats.skeleton_arcs);
  info->set_prepare_ms(s.stats.prepare_ms);
  info->set_bytes_held(s.stats.bytes_held);
  v1::PrepareParts* parts = info->mutable_prepare_parts();
  parts->set_inflate_ms(s.stats.inflate_ms);
  parts->set_raster_ms(s.stats.raster_ms);
  parts->set_skeleton_ms(s.stats.skeleton_ms);
  parts->set_corner_graph_ms(s.stats.corner_graph_ms);
  parts->set_corner_graph_bytes(s.stats.corner_graph_bytes);
  info->set_cached(s.cached);
  ToProtoVersion(s.version, info);
}

PlannerService::PlannerService(Deps deps)
    : plan_path_messages_(
          std::make_unique<ArenaAllocator<v1::PlanPathRequest, v1::PlanPathResponse>>()),
      plan_paths_messages_(
          std::make_unique<ArenaAllocator<v1::PlanPathsRequest, v1::PlanPathsResponse>>()),
      deps_(std::move(deps)),
      auth_(deps_.auth_token),
      reservations_(std::make_unique<ReservationBook>()) {
  SetMessageAllocatorFor_PlanPath(plan_path_messages_.get());
  SetMessageAllocatorFor_PlanPaths(plan_paths_messages_.get());
}

PlannerService::~PlannerService() = default;

grpc::Status PlannerService::Admit(const grpc::CallbackServerContext& ctx, bool mutating) const {
  if (mutating || deps_.auth_all_rpcs) {
    if (grpc::Status s = auth_.Check(ctx); !s.ok()) return s;
  }
  return CheckServing();
}

grpc::Status PlannerService::CheckServing() const {
  switch (state_.load()) {
    case State::kServing:
      return grpc::Status::OK;
    case State::kStarting:
      return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          "the server is starting (reading its map store); retry shortly");
    case State::kDraining:
      return grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
  }
  return grpc::Status(grpc::StatusCode::UNAVAILABLE, "not serving");
}

void PlannerService::Enqueue(WorkerPool* pool, Call* call, std::function<void()> work) {
  WorkerPool::Job job;
  job.deadline = call->deadline();
  job.run = [call, work = std::move(work)] {
    if (call->cancelled()) {
      call->Reply(StopStatus(StopReason::kCancelled, "before the call left the queue"));
      return;
    }
    work();
  };
  job.expired = [call] {
    call->Reply(grpc::Status(
        grpc::StatusCode::DEADLINE_EXCEEDED,
        absl::StrFormat("deadline exceeded after %.1f ms in the queue, before any work",
                        absl::ToDoubleMilliseconds(absl::Now() - call->arrival()))));
  };
  if (absl::Status s = pool->Submit(std::move(job)); !s.ok()) {
    call->Reply(ToGrpcStatus(s), /*overloaded=*/absl::IsResourceExhausted(s));
  }
}

// ---------------------------------------------------------------- planning

grpc::ServerUnaryReactor* PlannerService::PlanPath(grpc::CallbackServerContext* ctx,
                                                   const v1::PlanPathRequest* request,
                                                   v1::PlanPathResponse* response) {
  auto* call = new Call(this, "PlanPath", ctx);
  if (deps_.recorder != nullptr) deps_.recorder->Record(*request, call->arrival());
  // A reservation changes the server's state: it needs the token.
  grpc::Status s = Admit(*ctx, /*mutating=*/request->has_reserve());
  if (s.ok()) s = ToGrpcStatus(CheckPlanPath(*request));
  if (s.ok() && request->has_reserve()) s = ToGrpcStatus(CheckReserve(*request, NowUnixMs()));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.plan_pool, call,
          [this, call, request, response] { RunPlanPath(call, request, response); });
  return call;
}

namespace {

// One query of a plan job on its prepared map: the DP options checked
// against the map (when `resolve_dp`), Plan(), the metrics, the result.
// `batch_k` >= 0: a PlanPaths item, whose every outcome (a deadline too) is
// its result's; only a cancelled call fails the RPC. Otherwise PlanPath's
// rules: every outcome status_mapping.h maps to an error does.
grpc::Status PlanQuery(const PreparedMap& prepared, const PlanRequest& plan, bool resolve_dp,
                       const StopCondition& stop, int64_t queue_us, Metrics* metrics, int batch_k,
                       v1::PlanPathResponse* response) {
  // W, cell size and iterations against this map (core's messages).
  if (resolve_dp) {
    if (auto dp = ResolveDpOptions(prepared, plan.planner, plan.dp); !dp.ok()) {
      return ToGrpcStatus(dp.status());
    }
  }
  const PlanResult result = Plan(prepared, plan, stop);
  if (metrics != nullptr) {
    metrics->RecordPlan(PlannerKindName(plan.planner), PlanOutcomeName(result.outcome),
                        result.total_us * 1e-6);
  }
  if (batch_k < 0) {
    if (OutcomeIsRpcError(result.outcome)) return OutcomeRpcStatus(result.outcome, result.message);
  } else if (result.outcome == PlanOutcome::kCancelled) {
    return OutcomeRpcStatus(result.outcome,
                            absl::StrCat("queries[", batch_k, "]: ", result.message));
  }
  FillResult(result, queue_us, response);
  return grpc::Status::OK;
}

// A batch item that is not planned: its outcome and why.
void SkipItem(v1::PlanOutcome outcome, std::string message, v1::PlanPathResponse* out) {
  out->set_outcome(outcome);
  out->set_message(EscapeUntrusted(message));
}

// A batch stops planning this long before the call's deadline, so that the
// items already planned reach the client before it gives up on the call: a
// tenth of the call's budget, at most kMaxBatchReplyMargin.
constexpr absl::Duration kMaxBatchReplyMargin = absl::Milliseconds(100);

absl::Time BatchDeadline(absl::Time arrival, absl::Time deadline) {
  if (deadline == absl::InfiniteFuture()) return deadline;
  return deadline - std::min(kMaxBatchReplyMargin, (deadline - arrival) / 10);
}

}  // namespace

grpc::Status PlanPathOnMap(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                           const StopCondition& stop, int64_t queue_us, Metrics* metrics,
                           v1::PlanPathResponse* response) {
  return PlanQuery(prepared, ToPlanRequest(request.options(), request.start(), request.goal()),
                   /*resolve_dp=*/true, stop, queue_us, metrics, /*batch_k=*/-1, response);
}

void PlannerService::RunPlanJob(Call* call, const PlanJob& job) {
  const absl::Duration waited = absl::Now() - call->arrival();
  const int64_t queue_us = absl::ToInt64Microseconds(waited);
  deps_.metrics->RecordQueueWait(absl::ToDoubleSeconds(waited));
  const StopCondition stop = call->Stop();
  auto prepared = deps_.registry->Acquire(job.map_id, RobotRadiusOf(job.options), stop);
  if (!prepared.ok()) return call->Reply(ToGrpcStatus(prepared.status()));
  // The options are the same for every query: a fault in them is the
  // request's, checked once before any item.
  if (job.size > 0) {
    const PlanRequest first = job.query(0);
    if (auto dp = ResolveDpOptions(**prepared, first.planner, first.dp); !dp.ok()) {
      return call->Reply(ToGrpcStatus(dp.status()));
    }
  }
  // A batch's items stop a little before the call's deadline (see
  // BatchDeadline); a cancelled call still stops at once.
  const StopCondition item_stop =
      job.batch ? StopCondition(BatchDeadline(call->arrival(), call->deadline()),
                                [call] { return call->cancelled(); })
                : stop;
  for (int k = 0; k < job.size; ++k) {
    v1::PlanPathResponse* out = job.result(k);
    if (job.batch) {
      const StopReason why = item_stop.Check();
      if (why == StopReason::kCancelled) {
        return call->Reply(
            StopStatus(why, absl::StrCat("after ", k, " of ", job.size, " queries")));
      }
      if (why == StopReason::kDeadlineExceeded) {
        SkipItem(v1::OUTCOME_DEADLINE_EXCEEDED,
                 absl::StrCat("not planned: the call's deadline came after ", k, " of ", job.size,
                              " queries"),
                 out);
        continue;
      }
      if (absl::Status bad = job.check(k); !bad.ok()) {
        SkipItem(v1::OUTCOME_INVALID_ARGUMENT, std::string(bad.message()), out);
        continue;
      }
    }
    grpc::Status s = PlanQuery(**prepared, job.query(k), /*resolve_dp=*/false, item_stop, queue_us,
                               deps_.metrics, job.batch ? k : -1, out);
    if (!s.ok()) return call->Reply(s);
  }
  call->Reply(grpc::Status::OK);
}

void PlannerService::RunPlanPath(Call* call, const v1::PlanPathRequest* request,
                                 v1::PlanPathResponse* response) {
  if (request->has_reserve()) {  // Around the map's reservations: server/reservations.cc.
    return call->Reply(ReservePathJob(*reservations_, *deps_.registry, deps_.metrics, *request,
                                      call->Stop(), call->arrival(), response));
  }
  if (HasOrderFields(*request)) {  // Waypoints, headings, times: server/plan_orders.cc.
    const int64_t queue_us = absl::ToInt64Microseconds(absl::Now() - call->arrival());
    const StopCondition stop = call->Stop();
    auto prepared =
        deps_.registry->Acquire(request->map_id(), RobotRadiusOf(request->options()), stop);
    if (!prepared.ok()) return call->Reply(ToGrpcStatus(prepared.status()));
    return call->Reply(
        PlanOrderOnMap(**prepared, *request, stop, queue_us, deps_.metrics, response));
  }
  RunPlanJob(call,
             PlanJob{request->map_id(), request->options(), 1, /*batch=*/false,
                     [request](int) {
                       return ToPlanRequest(request->options(), request->start(), request->goal());
                     },
                     [response](int) { return response; }, [](int) { return absl::OkStatus(); }});
}

grpc::ServerUnaryReactor* PlannerService::PlanPaths(grpc::CallbackServerContext* ctx,
                                                    const v1::PlanPathsRequest* request,
                                                    v1::PlanPathsResponse* response) {
  auto* call = new Call(this, "PlanPaths", ctx);
  if (deps_.recorder != nullptr) deps_.recorder->Record(*request, call->arrival());
  grpc::Status s = Admit(*ctx, /*mutating=*/false);
  if (s.ok()) s = ToGrpcStatus(CheckPlanPaths(*request, deps_.limits.max_batch));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.plan_pool, call,
          [this, call, request, response] { RunPlanPaths(call, request, response); });
  return call;
}

void PlannerService::RunPlanPaths(Call* call, const v1::PlanPathsRequest* request,
                                  v1::PlanPathsResponse* response) {
  response->mutable_results()->Reserve(request->queries_size());
  RunPlanJob(call, PlanJob{request->map_id(), request->options(), request->queries_size(),
                           /*batch=*/true,
                           [request](int k) {
                             const v1::PlanQuery& q = request->queries(k);
                             return ToPlanRequest(request->options(), q.start(), q.goal());
                           },
                           [response](int) { return response->add_results(); },
                           [request](int k) { return CheckPlanQuery(request->queries(k), k); }});
}

grpc::ServerUnaryReactor* PlannerService::ValidatePath(grpc::CallbackServerContext* ctx,
                                                       const v1::ValidatePathRequest* request,
                                                       v1::ValidatePathResponse* response) {
  auto* call = new Call(this, "ValidatePath", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/false);
  if (s.ok()) s = ToGrpcStatus(CheckValidatePath(*request, deps_.limits.max_path_points));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.plan_pool, call,
          [this, call, request, response] { RunValidatePath(call, request, response); });
  return call;
}

void PlannerService::RunValidatePath(Call* call, const v1::ValidatePathRequest* request,
                                     v1::ValidatePathResponse* response) {
  std::optional<double> radius;
  if (request->has_robot_radius()) radius = request->robot_radius();
  auto prepared = deps_.registry->Acquire(request->map_id(), radius, call->Stop());
  if (!prepared.ok()) return call->Reply(ToGrpcStatus(prepared.status()));
  const CollisionChecker& checker = (*prepared)->checker();
  const StopCondition stop = call->Stop();
  Polyline path;
  path.reserve(request->path_size());
  for (const v1::Point& p : request->path()) path.emplace_back(p.x(), p.y());
  int first_invalid = -1;
  auto element = v1::ValidatePathResponse::INVALID_ELEMENT_NONE;
  std::string message;
  // Along the path: each point, then the segment that reaches it.
  for (size_t i = 0; i < path.size() && first_invalid < 0; ++i) {
    if (i % 1024 == 1023) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        return call->Reply(StopStatus(why, "while validating"));
      }
    }
    const v1::Point& p = request->path(static_cast<int>(i));
    if (!checker.Inside(path[i])) {
      first_invalid = static_cast<int>(i);
      element = v1::ValidatePathResponse::INVALID_ELEMENT_POINT;
      message = absl::StrCat("path[", i, "] ", PointText(p), " is outside the map");
    } else if (!checker.PointFree(path[i])) {
      first_invalid = static_cast<int>(i);
      element = v1::ValidatePathResponse::INVALID_ELEMENT_POINT;
      message = absl::StrCat("path[", i, "] ", PointText(p), " is inside an obstacle");
    } else if (i > 0 && !checker.SegmentFree(path[i - 1], path[i])) {
      first_invalid = static_cast<int>(i - 1);
      element = v1::ValidatePathResponse::INVALID_ELEMENT_SEGMENT;
      message =
          absl::StrCat("segment ", i - 1, " ", PointText(request->path(static_cast<int>(i - 1))),
                       " -> ", PointText(p), " crosses an obstacle");
    }
  }
  response->set_valid(first_invalid < 0);
  response->set_first_invalid_index(first_invalid);
  response->set_first_invalid_element(element);
  response->set_message(first_invalid < 0 ? "path is free" : message);
  response->set_length(PathLength(path));
  call->Reply(grpc::Status::OK);
}

grpc::ServerUnaryReactor* PlannerService::Ping(grpc::CallbackServerContext* ctx,
                                               const v1::PingRequest* request,
                                               v1::PingResponse* response) {
  auto* call = new Call(this, "Ping", ctx);
  if (grpc::Status s = Admit(*ctx, /*mutating=*/false); !s.ok()) {
    call->Reply(s);
    return call;
  }
  response->set_payload(request->payload());
  response->set_server_id(deps_.server_id);
  if (!request->via_pool()) {
    call->Reply(grpc::Status::OK);
    return call;
  }
  Enqueue(deps_.plan_pool, call, [call] { call->Reply(grpc::Status::OK); });
  return call;
}

grpc::ServerUnaryReactor* PlannerService::RenderPath(grpc::CallbackServerContext* ctx,
                                                     const v1::RenderPathRequest* request,
                                                     v1::RenderPathResponse* response) {
  auto* call = new Call(this, "RenderPath", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/false);
  if (s.ok()) s = ToGrpcStatus(CheckRenderPath(*request));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.plan_pool, call, [this, call, request, response] {
    call->Reply(RenderPathJob(*deps_.registry, deps_.metrics, *request, call->Stop(),
                              call->arrival(), response));
  });
  return call;
}

}  // namespace dpnav::server
