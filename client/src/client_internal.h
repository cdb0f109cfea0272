// Private to the client library (client/src/): the state behind
// dpnav::Client (Client::Impl: channels, deadlines, the reconnect attempt,
// call accounting, remembered registrations) and the plumbing every call
// shares (the blocking and asynchronous call templates, the stub adapters).
// Not installed; nothing outside client/src/ includes it.
//
// Thread-safety: Client::Impl is safe to use from any thread (atomics, and
// mutexes around the call count and the remembered maps); the free functions
// are pure.
#ifndef DPNAV_CLIENT_SRC_CLIENT_INTERNAL_H_
#define DPNAV_CLIENT_SRC_CLIENT_INTERNAL_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "dpnav/client.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace dpnav {
namespace client_internal {

using Stub = v1::PathPlanner::Stub;
using AsyncStub = Stub::async_interface;

// The methods gRPC may retry (the service config's retryableStatusCodes): all
// but DeleteMap (deleting twice would turn a success into NOT_FOUND). The
// same rule for the client's own reconnect attempt (Impl::ReconnectUntil).
template <typename Req>
constexpr bool kIdempotent =
    !std::is_same_v<Req, v1::DeleteMapRequest> && !std::is_same_v<Req, v1::ReleasePathRequest>;

inline absl::Status ToAbsl(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

// The map id a request refers to, for the NOT_FOUND re-registration.
template <typename Req>
const std::string* MapIdOf(const Req& request) {
  if constexpr (requires { request.map_id(); }) {
    return &request.map_id();
  } else {
    return nullptr;
  }
}
template <typename Req>
void SetMapId(Req* request, const std::string& id) {
  if constexpr (requires { request->set_map_id(id); }) request->set_map_id(id);
}

// One adapter pair per RPC (the generated methods are overloaded, so they
// cannot be named as member pointers without casts).
#define DPNAV_CLIENT_ADAPTERS(Method)                                                             \
  inline grpc::Status Method##SyncFn(Stub* s, grpc::ClientContext* c,                             \
                                     const v1::Method##Request& q, v1::Method##Response* r) {     \
    return s->Method(c, q, r);                                                                    \
  }                                                                                               \
  inline void Method##AsyncFn(AsyncStub* s, grpc::ClientContext* c, const v1::Method##Request* q, \
                              v1::Method##Response* r, std::function<void(grpc::Status)> f) {     \
    s->Method(c, q, r, std::move(f));                                                             \
  }
DPNAV_CLIENT_ADAPTERS(RegisterMap)
DPNAV_CLIENT_ADAPTERS(PlanPath)
DPNAV_CLIENT_ADAPTERS(PlanPaths)
DPNAV_CLIENT_ADAPTERS(ValidatePath)
DPNAV_CLIENT_ADAPTERS(ListMaps)
DPNAV_CLIENT_ADAPTERS(GetMap)
DPNAV_CLIENT_ADAPTERS(DeleteMap)
DPNAV_CLIENT_ADAPTERS(Ping)
DPNAV_CLIENT_ADAPTERS(RenderPath)
DPNAV_CLIENT_ADAPTERS(PlanFleet)
DPNAV_CLIENT_ADAPTERS(ReleasePath)
#undef DPNAV_CLIENT_ADAPTERS

}  // namespace client_internal

class Client::Impl : public std::enable_shared_from_this<Client::Impl> {
 public:
  using Deadline = absl::Time;
  using Stub = client_internal::Stub;
  using AsyncStub = client_internal::AsyncStub;
  template <typename Req, typename Resp>
  using AsyncFn = void (*)(AsyncStub*, grpc::ClientContext*, const Req*, Resp*,
                           std::function<void(grpc::Status)>);
  template <typename Req, typename Resp>
  using SyncFn = grpc::Status (*)(Stub*, grpc::ClientContext*, const Req&, Resp*);

  explicit Impl(ClientOptions options) : options_(std::move(options)) {}

  // Creates the channels (connecting lazily) and their stubs.
  absl::Status Init();

  const ClientOptions& options() const { return options_; }

  Deadline DeadlineFor(const CallOptions& call) const;
  void Configure(grpc::ClientContext* ctx, Deadline deadline, bool wait_for_ready = false) const;

  // --- Waiting for a server to come back ----------------------------------
  // gRPC's retries of UNAVAILABLE are over within about a second (jittered
  // backoff, at most 5 attempts), and a channel whose server went away fails
  // calls at once until its next reconnect attempt. So an idempotent call that
  // still ends UNAVAILABLE is sent once more with wait_for_ready, which holds
  // it until a connection is up: a server restarting takes it as soon as it
  // listens. The wait ends at `reconnect_wait` or the call's deadline. Only
  // once a server has answered this client: a target that never answered
  // (wrong address, TLS refused) fails as fast as gRPC fails it.
  // Returns the time that attempt may take, or nullopt for no attempt.
  template <typename Req>
  std::optional<Deadline> ReconnectUntil(const grpc::Status& status, Deadline deadline) const {
    if (!client_internal::kIdempotent<Req>) return std::nullopt;
    return ReconnectUntilIdempotent(status, deadline);
  }
  // The reconnect attempt's status as the caller sees it: if it only ran
  // out of the reconnect wait (not the call's deadline), the original
  // UNAVAILABLE, saying how long no server could be reached.
  grpc::Status AfterReconnect(const grpc::Status& original, const grpc::Status& attempt,
                              Deadline until, Deadline deadline) const;
  // Notes that a server answered (any status a server, not the transport,
  // gives).
  void NoteAnswer(const grpc::Status& status);

  size_t NextIndex() { return next_.fetch_add(1, std::memory_order_relaxed) % stubs_.size(); }

  // --- Accounting of logical calls (the destructor waits for them) -------
  void BeginCall();
  void EndCall();
  void WaitIdle();

  // --- Remembered registrations ------------------------------------------
  void Remember(const std::string& id, std::shared_ptr<const v1::RegisterMapRequest> request);
  void Forget(const std::string& id);
  std::shared_ptr<const v1::RegisterMapRequest> Lookup(const std::string& id);
  bool ShouldReregister(const grpc::Status& status, const std::string* map_id);

  ClientStats Stats();

  // --- Blocking calls ------------------------------------------------------
  template <typename Req, typename Resp>
  absl::StatusOr<Resp> CallSync(SyncFn<Req, Resp> fn, const Req& request, Deadline deadline,
                                bool may_reregister);

  absl::StatusOr<v1::RegisterMapResponse> RegisterSync(
      std::shared_ptr<const v1::RegisterMapRequest> request, Deadline deadline);
  absl::StatusOr<std::string> ReregisterSync(const std::string& id, Deadline deadline);

  // --- Asynchronous calls ----------------------------------------------------
  // Starts one RPC; `done` gets the final result (after at most one
  // re-registration and retry). No accounting here: callers do that.
  // `reconnect`: this is the reconnect attempt (ReconnectUntil), with
  // wait_for_ready until reconnect->until; reconnect->original is the
  // UNAVAILABLE it follows.
  struct ReconnectAttempt {
    Deadline until;
    grpc::Status original;
  };
  template <typename Req, typename Resp>
  void StartAsync(AsyncFn<Req, Resp> fn, Req request, Deadline deadline, bool may_reregister,
                  Callback<Resp> done, std::optional<ReconnectAttempt> reconnect = std::nullopt);

  void RegisterAsync(std::shared_ptr<const v1::RegisterMapRequest> request, Deadline deadline,
                     Callback<v1::RegisterMapResponse> done);
  // One registration in flight per map id; concurrent NOT_FOUNDs wait on it.
  void ReregisterAsync(const std::string& id, Deadline deadline,
                       std::function<void(absl::StatusOr<std::string>)> waiter);

  absl::StatusOr<HealthStatus> Health(const std::string& service, Deadline deadline);

 private:
  std::optional<Deadline> ReconnectUntilIdempotent(const grpc::Status& status,
                                                   Deadline deadline) const;
  static absl::Status ReregisterFailed(const grpc::Status& original, const absl::Status& why);

  const ClientOptions options_;
  std::vector<std::shared_ptr<grpc::Channel>> channels_;
  std::vector<std::unique_ptr<Stub>> stubs_;
  std::vector<std::unique_ptr<grpc::health::v1::Health::Stub>> health_;
  std::atomic<uint64_t> next_{0};
  std::atomic<int64_t> started_{0};
  std::atomic<int64_t> reregistrations_{0};
  std::atomic<bool> answered_{false};  // A server has answered a call.

  absl::Mutex flight_mu_;
  int64_t in_flight_ ABSL_GUARDED_BY(flight_mu_) = 0;

  absl::Mutex maps_mu_;
  absl::flat_hash_map<std::string, std::shared_ptr<const v1::RegisterMapRequest>> registered_
      ABSL_GUARDED_BY(maps_mu_);
  absl::flat_hash_map<std::string, std::vector<std::function<void(absl::StatusOr<std::string>)>>>
      pending_ ABSL_GUARDED_BY(maps_mu_);
};

template <typename Req, typename Resp>
absl::StatusOr<Resp> Client::Impl::CallSync(SyncFn<Req, Resp> fn, const Req& request,
                                            Deadline deadline, bool may_reregister) {
  grpc::ClientContext ctx;
  Configure(&ctx, deadline);
  Resp response;
  grpc::Status status = fn(stubs_[NextIndex()].get(), &ctx, request, &response);
  NoteAnswer(status);
  if (status.ok()) return response;
  if (std::optional<Deadline> until = ReconnectUntil<Req>(status, deadline)) {
    grpc::ClientContext again_ctx;
    Configure(&again_ctx, *until, /*wait_for_ready=*/true);
    Resp again_response;
    grpc::Status again = fn(stubs_[NextIndex()].get(), &again_ctx, request, &again_response);
    NoteAnswer(again);
    if (again.ok()) return again_response;
    status = AfterReconnect(status, again, *until, deadline);
  }
  const std::string* map_id = client_internal::MapIdOf(request);
  if (may_reregister && ShouldReregister(status, map_id)) {
    absl::StatusOr<std::string> new_id = ReregisterSync(*map_id, deadline);
    if (!new_id.ok()) return ReregisterFailed(status, new_id.status());
    Req again = request;
    client_internal::SetMapId(&again, *new_id);
    return CallSync(fn, again, deadline, /*may_reregister=*/false);
  }
  return client_internal::ToAbsl(status);
}

template <typename Req, typename Resp>
void Client::Impl::StartAsync(AsyncFn<Req, Resp> fn, Req request, Deadline deadline,
                              bool may_reregister, Callback<Resp> done,
                              std::optional<ReconnectAttempt> reconnect) {
  struct State {
    grpc::ClientContext ctx;
    Req request;
    Resp response;
  };
  auto state = std::make_shared<State>();
  state->request = std::move(request);
  if (reconnect.has_value()) {
    Configure(&state->ctx, reconnect->until, /*wait_for_ready=*/true);
  } else {
    Configure(&state->ctx, deadline);
  }
  auto self = shared_from_this();
  AsyncStub* stub = stubs_[NextIndex()]->async();
  fn(stub, &state->ctx, &state->request, &state->response,
     [self, state, fn, deadline, may_reregister, reconnect = std::move(reconnect),
      done = std::move(done)](grpc::Status status) mutable {
       self->NoteAnswer(status);
       if (status.ok()) {
         done(std::move(state->response));
         return;
       }
       if (reconnect.has_value()) {
         status = self->AfterReconnect(reconnect->original, status, reconnect->until, deadline);
       } else if (std::optional<Deadline> until = self->ReconnectUntil<Req>(status, deadline)) {
         self->StartAsync(fn, std::move(state->request), deadline, may_reregister, std::move(done),
                          ReconnectAttempt{*until, status});
         return;
       }
       const std::string* map_id = client_internal::MapIdOf(state->request);
       if (may_reregister && self->ShouldReregister(status, map_id)) {
         std::string id = *map_id;
         self->ReregisterAsync(
             id, deadline,
             [self, state, fn, deadline, status,
              done = std::move(done)](absl::StatusOr<std::string> new_id) mutable {
               if (!new_id.ok()) {
                 done(ReregisterFailed(status, new_id.status()));
                 return;
               }
               Req again = std::move(state->request);
               client_internal::SetMapId(&again, *new_id);
               self->StartAsync(fn, std::move(again), deadline, false, std::move(done));
             });
         return;
       }
       done(client_internal::ToAbsl(status));
     });
}

namespace client_internal {

// Wraps a user callback so the Client counts the call as in flight until
// the callback has returned.
template <typename T>
Client::Callback<T> Counted(std::shared_ptr<Client::Impl> impl, Client::Callback<T> done) {
  impl->BeginCall();
  return [impl = std::move(impl), done = std::move(done)](absl::StatusOr<T> result) {
    done(std::move(result));
    impl->EndCall();
  };
}

}  // namespace client_internal
}  // namespace dpnav

#endif  // DPNAV_CLIENT_SRC_CLIENT_INTERNAL_H_
