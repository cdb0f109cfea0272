// PlannerService's per-call reactor, shared by the files that implement the
// service's handlers (planner_service.cc: planning; planner_service_admin.cc:
// maps and live maps). Private to the server library.
//
// Thread-safety: a Call is used by one handler and then by the one worker that
// runs its job; cancelled() may be read from any thread.
#ifndef DPNAV_SERVER_PLANNER_CALL_H_
#define DPNAV_SERVER_PLANNER_CALL_H_

#include <atomic>
#include <chrono>
#include <string>

#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/planning/stop_condition.h"
#include "grpcpp/grpcpp.h"
#include "server/metrics.h"
#include "server/planner_service.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"
#include "spdlog/spdlog.h"

namespace dpnav::server {

// How long a client should wait before resending a call a full queue refused
// (grpc-retry-pushback-ms). Short: the retry is a new round-robin pick, most
// likely another replica, and a queue frees a slot per finished job.
inline constexpr char kOverloadPushbackMs[] = "20";

// One RPC in flight. Owned by gRPC from the handler's return until OnDone.
// Exactly one Reply() per call, from the reactor (fast failures) or from the
// worker that ran the job; nothing touches the Call after its Reply().
class PlannerService::Call final : public grpc::ServerUnaryReactor {
 public:
  Call(PlannerService* service, absl::string_view method, grpc::CallbackServerContext* ctx)
      : service_(service),
        ctx_(ctx),
        metrics_(service->deps_.metrics),
        method_(method),
        arrival_(absl::Now()) {
    service_->calls_in_flight_.fetch_add(1);
    const auto deadline = ctx->deadline();
    deadline_ = deadline == std::chrono::system_clock::time_point::max()
                    ? absl::InfiniteFuture()
                    : absl::FromChrono(deadline);
  }

  void OnCancel() override { cancelled_.store(true, std::memory_order_relaxed); }
  void OnDone() override {
    PlannerService* service = service_;
    delete this;
    service->calls_in_flight_.fetch_sub(1);
  }

  // Every answer passes here: a message that quotes a request (a parser's
  // excerpt of a map file, a name) is escaped once, for the wire and the log.
  // `overloaded`: a full queue refused the call, which any replica may take
  // after the pushback. Every other RESOURCE_EXHAUSTED is a limit the request
  // breaks, and a negative pushback tells the client's gRPC retry policy
  // never to resend it.
  void Reply(const grpc::Status& status, bool overloaded = false) {
    if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ctx_->AddTrailingMetadata("grpc-retry-pushback-ms", overloaded ? kOverloadPushbackMs : "-1");
    }
    const double seconds = absl::ToDoubleSeconds(absl::Now() - arrival_);
    const absl::string_view code = GrpcCodeName(status.error_code());
    metrics_->RecordRpc(method_, code, seconds);
    if (status.ok()) {
      if (spdlog::should_log(spdlog::level::debug)) {
        spdlog::debug("{} {} {:.3f} ms", std::string(method_), std::string(code), seconds * 1e3);
      }
      Finish(status);
      return;
    }
    grpc::Status escaped(status.error_code(), EscapeUntrusted(status.error_message()),
                         status.error_details());
    if (spdlog::should_log(spdlog::level::debug)) {
      spdlog::debug("{} {} {:.3f} ms: {}", std::string(method_), std::string(code), seconds * 1e3,
                    escaped.error_message());
    }
    Finish(escaped);
  }

  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
  absl::Time arrival() const { return arrival_; }
  absl::Time deadline() const { return deadline_; }
  // Valid until Reply().
  StopCondition Stop() const {
    return StopCondition(deadline_, [this] { return cancelled(); });
  }

 private:
  PlannerService* const service_;
  grpc::CallbackServerContext* const ctx_;
  Metrics* const metrics_;
  const absl::string_view method_;  // A literal.
  const absl::Time arrival_;
  absl::Time deadline_;
  std::atomic<bool> cancelled_{false};
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_PLANNER_CALL_H_
