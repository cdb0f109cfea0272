// dpnav::Client: channels, deadlines, the service config with gRPC retries,
// and the re-registration of maps a server does not know (see client.h).
#include "dpnav/client.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "google/protobuf/descriptor.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace dpnav {
namespace {

using Stub = v1::PathPlanner::Stub;
using AsyncStub = Stub::async_interface;

constexpr char kServiceName[] = "dpnav.v1.PathPlanner";

// The methods gRPC may retry (kRetryableCodes): all but DeleteMap (deleting
// twice would turn a success into NOT_FOUND).
constexpr const char* kIdempotentMethods[] = {"PlanPath", "PlanPaths", "ValidatePath",
                                              "GetMap",   "ListMaps",  "RegisterMap",
                                              "Ping",     "RenderPath"};

// UNAVAILABLE: no server, or one starting or going away. CANCELLED from the
// server: a call that reached a server as it shut down but was never handed
// to a handler is ended with CANCELLED by gRPC core (grpc/grpc#41785), and
// calls still running past the shutdown grace are cancelled too. gRPC never
// retries a call the client itself cancelled or whose deadline passed, so
// this retries only what the server gave up on. RESOURCE_EXHAUSTED: a
// replica whose queue is full refuses at once and says how long to wait
// (grpc-retry-pushback-ms), and the next attempt is a fresh round-robin pick,
// so load moving off a lost replica costs no call. Limits a request breaks
// come with a negative pushback, which tells gRPC not to retry them.
constexpr char kRetryableCodes[] = R"(["UNAVAILABLE", "CANCELLED", "RESOURCE_EXHAUSTED"])";

// The same rule for the client's own reconnect attempt (ReconnectUntil).
template <typename Req>
constexpr bool kIdempotent = !std::is_same_v<Req, v1::DeleteMapRequest>;

absl::Status ToAbsl(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

std::string JsonDuration(absl::Duration d) {
  return absl::StrFormat("%.3fs", std::max(0.001, absl::ToDoubleSeconds(d)));
}

absl::StatusOr<std::string> ReadPem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read PEM file ", path));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (buffer.str().empty()) return absl::InvalidArgumentError(absl::StrCat(path, " is empty"));
  return buffer.str();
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

}  // namespace

const char* HealthStatusName(HealthStatus status) {
  switch (status) {
    case HealthStatus::kServing:
      return "SERVING";
    case HealthStatus::kNotServing:
      return "NOT_SERVING";
    case HealthStatus::kServiceUnknown:
      return "SERVICE_UNKNOWN";
    case HealthStatus::kUnknown:
      break;
  }
  return "UNKNOWN";
}

absl::StatusOr<TlsOptions> TlsOptions::FromFiles(const std::string& root_ca_path,
                                                 const std::string& client_cert_path,
                                                 const std::string& client_key_path) {
  TlsOptions tls;
  tls.enabled = true;
  if (!root_ca_path.empty()) {
    auto pem = ReadPem(root_ca_path);
    if (!pem.ok()) return pem.status();
    tls.root_ca_pem = *std::move(pem);
  }
  if (!client_cert_path.empty()) {
    auto pem = ReadPem(client_cert_path);
    if (!pem.ok()) return pem.status();
    tls.client_cert_pem = *std::move(pem);
  }
  if (!client_key_path.empty()) {
    auto pem = ReadPem(client_key_path);
    if (!pem.ok()) return pem.status();
    tls.client_key_pem = *std::move(pem);
  }
  return tls;
}

// The client's one planner table: dpnav.v1.Planner's values themselves,
// PLANNER_DP_PLUS <-> "dp_plus" (the client library does not link core).
std::string PlannerName(v1::Planner planner) {
  const google::protobuf::EnumValueDescriptor* value =
      v1::Planner_descriptor()->FindValueByNumber(planner);
  if (value == nullptr || planner == v1::PLANNER_UNSPECIFIED) return "";
  return absl::AsciiStrToLower(absl::StripPrefix(value->name(), "PLANNER_"));
}

absl::StatusOr<v1::Planner> PlannerFromName(const std::string& name) {
  const google::protobuf::EnumDescriptor* planners = v1::Planner_descriptor();
  std::vector<std::string> names;
  for (int k = 0; k < planners->value_count(); ++k) {
    const auto planner = static_cast<v1::Planner>(planners->value(k)->number());
    if (planner == v1::PLANNER_UNSPECIFIED) continue;
    if (PlannerName(planner) == name) return planner;
    names.push_back(PlannerName(planner));
  }
  std::string expected = names.empty() ? "" : names.back();
  if (names.size() > 1) {
    names.pop_back();
    expected = absl::StrCat(absl::StrJoin(names, ", "), " or ", expected);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown planner '", name, "' (expected ", expected, ")"));
}

std::string OutcomeName(v1::PlanOutcome outcome) {
  std::string name = v1::PlanOutcome_Name(outcome);
  if (name.rfind("OUTCOME_", 0) == 0) name = name.substr(8);
  return name.empty() ? absl::StrCat("OUTCOME_", static_cast<int>(outcome)) : name;
}

std::string ServiceConfigJson(const ClientOptions& options) {
  std::vector<std::string> names;
  for (const char* method : kIdempotentMethods) {
    names.push_back(absl::StrFormat(R"({"service": "%s", "method": "%s"})", kServiceName, method));
  }
  std::string method_config;
  if (options.retry.max_attempts > 1) {
    method_config = absl::StrFormat(
        R"({"name": [%s], "retryPolicy": {"maxAttempts": %d, "initialBackoff": "%s", )"
        R"("maxBackoff": "%s", "backoffMultiplier": %g, "retryableStatusCodes": %s}})",
        absl::StrJoin(names, ", "), std::min(options.retry.max_attempts, 5),
        JsonDuration(options.retry.initial_backoff), JsonDuration(options.retry.max_backoff),
        options.retry.backoff_multiplier, kRetryableCodes);
  }
  return absl::StrFormat(R"({"loadBalancingConfig": [{"%s": {}}], "methodConfig": [%s]})",
                         options.lb_policy, method_config);
}

class Client::Impl : public std::enable_shared_from_this<Client::Impl> {
 public:
  using Deadline = absl::Time;
  template <typename Req, typename Resp>
  using AsyncFn = void (*)(AsyncStub*, grpc::ClientContext*, const Req*, Resp*,
                           std::function<void(grpc::Status)>);
  template <typename Req, typename Resp>
  using SyncFn = grpc::Status (*)(Stub*, grpc::ClientContext*, const Req&, Resp*);

  explicit Impl(ClientOptions options) : options_(std::move(options)) {}

  absl::Status Init() {
    std::shared_ptr<grpc::ChannelCredentials> creds;
    if (options_.tls.enabled) {
      grpc::SslCredentialsOptions ssl;
      ssl.pem_root_certs = options_.tls.root_ca_pem;
      ssl.pem_cert_chain = options_.tls.client_cert_pem;
      ssl.pem_private_key = options_.tls.client_key_pem;
      creds = grpc::SslCredentials(ssl);
    } else {
      creds = grpc::InsecureChannelCredentials();
    }
    const int backoff_ms = static_cast<int>(
        std::max<int64_t>(1, absl::ToInt64Milliseconds(options_.max_reconnect_backoff)));
    for (int i = 0; i < options_.channels; ++i) {
      grpc::ChannelArguments args;
      args.SetServiceConfigJSON(ServiceConfigJson(options_));
      // Ours is the policy; a resolver's service config does not replace it.
      args.SetInt(GRPC_ARG_SERVICE_CONFIG_DISABLE_RESOLUTION, 1);
      args.SetInt(GRPC_ARG_ENABLE_RETRIES, options_.retry.max_attempts > 1 ? 1 : 0);
      // Let RegisterMap calls with maps of a few MB still be retried.
      args.SetInt(GRPC_ARG_PER_RPC_RETRY_BUFFER_SIZE, 16 << 20);
      args.SetMaxReceiveMessageSize(options_.max_receive_message_bytes);
      args.SetMaxSendMessageSize(-1);
      args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, backoff_ms);
      args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, std::min(backoff_ms, 100));
      // (GRPC_ARG_MIN_RECONNECT_BACKOFF_MS stays at gRPC's default: it is
      // also the connect timeout, and a short one fails slow TLS handshakes.)
      // Separate connections per channel: a private subchannel pool, and
      // args that differ between channels and between clients.
      args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
      args.SetInt("dpnav.channel_tag", options_.channel_tag);
      args.SetInt("dpnav.channel_index", i);
      if (!options_.tls.server_name_override.empty()) {
        args.SetSslTargetNameOverride(options_.tls.server_name_override);
      }
      auto channel = grpc::CreateCustomChannel(options_.target, creds, args);
      if (channel == nullptr) return absl::InternalError("cannot create a gRPC channel");
      stubs_.push_back(v1::PathPlanner::NewStub(channel));
      health_.push_back(grpc::health::v1::Health::NewStub(channel));
      channels_.push_back(std::move(channel));
    }
    return absl::OkStatus();
  }

  const ClientOptions& options() const { return options_; }

  Deadline DeadlineFor(const CallOptions& call) const {
    absl::Duration timeout =
        call.timeout > absl::ZeroDuration() ? call.timeout : options_.default_deadline;
    return absl::Now() + timeout;
  }

  void Configure(grpc::ClientContext* ctx, Deadline deadline, bool wait_for_ready = false) const {
    ctx->set_deadline(absl::ToChronoTime(deadline));
    if (!options_.bearer_token.empty()) {
      ctx->AddMetadata("authorization", absl::StrCat("Bearer ", options_.bearer_token));
    }
    if (options_.wait_for_ready || wait_for_ready) ctx->set_wait_for_ready(true);
  }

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
    if (!kIdempotent<Req> || status.error_code() != grpc::StatusCode::UNAVAILABLE ||
        options_.wait_for_ready || options_.reconnect_wait <= absl::ZeroDuration() ||
        !answered_.load(std::memory_order_relaxed)) {
      return std::nullopt;
    }
    const Deadline until = std::min(deadline, absl::Now() + options_.reconnect_wait);
    if (until <= absl::Now()) return std::nullopt;
    return until;
  }
  // The reconnect attempt's status as the caller sees it: if it only ran
  // out of the reconnect wait (not the call's deadline), the original
  // UNAVAILABLE, saying how long no server could be reached.
  grpc::Status AfterReconnect(const grpc::Status& original, const grpc::Status& attempt,
                              Deadline until, Deadline deadline) const {
    if (attempt.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED && until < deadline) {
      return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                          absl::StrCat(original.error_message(), " (no server reachable within ",
                                       absl::FormatDuration(options_.reconnect_wait), ")"));
    }
    return attempt;
  }
  // Notes that a server answered (any status a server, not the transport,
  // gives).
  void NoteAnswer(const grpc::Status& status) {
    switch (status.error_code()) {
      case grpc::StatusCode::UNAVAILABLE:
      case grpc::StatusCode::DEADLINE_EXCEEDED:
      case grpc::StatusCode::CANCELLED:
        return;
      default:
        if (!answered_.load(std::memory_order_relaxed)) {
          answered_.store(true, std::memory_order_relaxed);
        }
    }
  }

  size_t NextIndex() { return next_.fetch_add(1, std::memory_order_relaxed) % stubs_.size(); }

  // --- Accounting of logical calls (the destructor waits for them) -------
  void BeginCall() {
    started_.fetch_add(1, std::memory_order_relaxed);
    absl::MutexLock lock(&flight_mu_);
    ++in_flight_;
  }
  void EndCall() {
    absl::MutexLock lock(&flight_mu_);
    --in_flight_;
  }
  void WaitIdle() {
    absl::MutexLock lock(&flight_mu_);
    flight_mu_.Await(absl::Condition(
        +[](int64_t* n) { return *n == 0; }, &in_flight_));
  }

  // --- Remembered registrations ------------------------------------------
  void Remember(const std::string& id, std::shared_ptr<const v1::RegisterMapRequest> request) {
    absl::MutexLock lock(&maps_mu_);
    registered_[id] = std::move(request);
  }
  void Forget(const std::string& id) {
    absl::MutexLock lock(&maps_mu_);
    registered_.erase(id);
  }
  std::shared_ptr<const v1::RegisterMapRequest> Lookup(const std::string& id) {
    absl::MutexLock lock(&maps_mu_);
    auto it = registered_.find(id);
    return it == registered_.end() ? nullptr : it->second;
  }
  bool ShouldReregister(const grpc::Status& status, const std::string* map_id) {
    return options_.reregister_on_not_found && map_id != nullptr &&
           status.error_code() == grpc::StatusCode::NOT_FOUND && Lookup(*map_id) != nullptr;
  }

  ClientStats Stats() {
    ClientStats stats;
    stats.calls_started = started_.load(std::memory_order_relaxed);
    stats.reregistrations = reregistrations_.load(std::memory_order_relaxed);
    {
      absl::MutexLock lock(&flight_mu_);
      stats.in_flight = in_flight_;
    }
    absl::MutexLock lock(&maps_mu_);
    stats.remembered_maps = static_cast<int64_t>(registered_.size());
    return stats;
  }

  // --- Blocking calls ------------------------------------------------------
  template <typename Req, typename Resp>
  absl::StatusOr<Resp> CallSync(SyncFn<Req, Resp> fn, const Req& request, Deadline deadline,
                                bool may_reregister) {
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
    const std::string* map_id = MapIdOf(request);
    if (may_reregister && ShouldReregister(status, map_id)) {
      absl::StatusOr<std::string> new_id = ReregisterSync(*map_id, deadline);
      if (!new_id.ok()) return ReregisterFailed(status, new_id.status());
      Req again = request;
      SetMapId(&again, *new_id);
      return CallSync(fn, again, deadline, /*may_reregister=*/false);
    }
    return ToAbsl(status);
  }

  absl::StatusOr<v1::RegisterMapResponse> RegisterSync(
      std::shared_ptr<const v1::RegisterMapRequest> request, Deadline deadline) {
    auto response = CallSync<v1::RegisterMapRequest, v1::RegisterMapResponse>(
        &RegisterMapSyncFn, *request, deadline, false);
    if (response.ok()) Remember(response->map_id(), std::move(request));
    return response;
  }

  absl::StatusOr<std::string> ReregisterSync(const std::string& id, Deadline deadline) {
    auto request = Lookup(id);
    if (request == nullptr) return absl::NotFoundError("map not remembered");
    reregistrations_.fetch_add(1, std::memory_order_relaxed);
    auto response = RegisterSync(request, deadline);
    if (!response.ok()) return response.status();
    return response->map_id();
  }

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
                  Callback<Resp> done, std::optional<ReconnectAttempt> reconnect = std::nullopt) {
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
           self->StartAsync(fn, std::move(state->request), deadline, may_reregister,
                            std::move(done), ReconnectAttempt{*until, status});
           return;
         }
         const std::string* map_id = MapIdOf(state->request);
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
                 SetMapId(&again, *new_id);
                 self->StartAsync(fn, std::move(again), deadline, false, std::move(done));
               });
           return;
         }
         done(ToAbsl(status));
       });
  }

  void RegisterAsync(std::shared_ptr<const v1::RegisterMapRequest> request, Deadline deadline,
                     Callback<v1::RegisterMapResponse> done) {
    auto self = shared_from_this();
    StartAsync<v1::RegisterMapRequest, v1::RegisterMapResponse>(
        &RegisterMapAsyncFn, *request, deadline, false,
        [self, request, done = std::move(done)](absl::StatusOr<v1::RegisterMapResponse> r) {
          if (r.ok()) self->Remember(r->map_id(), request);
          done(std::move(r));
        });
  }

  // One registration in flight per map id; concurrent NOT_FOUNDs wait on it.
  void ReregisterAsync(const std::string& id, Deadline deadline,
                       std::function<void(absl::StatusOr<std::string>)> waiter) {
    std::shared_ptr<const v1::RegisterMapRequest> request;
    {
      absl::MutexLock lock(&maps_mu_);
      auto it = registered_.find(id);
      if (it != registered_.end()) request = it->second;
      if (request != nullptr) {
        auto& waiters = pending_[id];
        waiters.push_back(std::move(waiter));
        if (waiters.size() > 1) return;
      }
    }
    if (request == nullptr) {
      waiter(absl::NotFoundError("map not remembered"));
      return;
    }
    reregistrations_.fetch_add(1, std::memory_order_relaxed);
    auto self = shared_from_this();
    RegisterAsync(request, deadline, [self, id](absl::StatusOr<v1::RegisterMapResponse> r) {
      std::vector<std::function<void(absl::StatusOr<std::string>)>> waiters;
      {
        absl::MutexLock lock(&self->maps_mu_);
        auto it = self->pending_.find(id);
        if (it != self->pending_.end()) {
          waiters = std::move(it->second);
          self->pending_.erase(it);
        }
      }
      absl::StatusOr<std::string> result =
          r.ok() ? absl::StatusOr<std::string>(r->map_id()) : r.status();
      for (auto& w : waiters) w(result);
    });
  }

  absl::StatusOr<HealthStatus> Health(const std::string& service, Deadline deadline) {
    grpc::ClientContext ctx;
    Configure(&ctx, deadline);
    grpc::health::v1::HealthCheckRequest request;
    request.set_service(service);
    grpc::health::v1::HealthCheckResponse response;
    grpc::Status status = health_[NextIndex()]->Check(&ctx, request, &response);
    if (!status.ok()) return ToAbsl(status);
    switch (response.status()) {
      case grpc::health::v1::HealthCheckResponse::SERVING:
        return HealthStatus::kServing;
      case grpc::health::v1::HealthCheckResponse::NOT_SERVING:
        return HealthStatus::kNotServing;
      case grpc::health::v1::HealthCheckResponse::SERVICE_UNKNOWN:
        return HealthStatus::kServiceUnknown;
      default:
        return HealthStatus::kUnknown;
    }
  }

  // Adapters from the generated stub's overload sets to plain functions.
  static grpc::Status RegisterMapSyncFn(Stub* s, grpc::ClientContext* c,
                                        const v1::RegisterMapRequest& q,
                                        v1::RegisterMapResponse* r) {
    return s->RegisterMap(c, q, r);
  }
  static void RegisterMapAsyncFn(AsyncStub* s, grpc::ClientContext* c,
                                 const v1::RegisterMapRequest* q, v1::RegisterMapResponse* r,
                                 std::function<void(grpc::Status)> f) {
    s->RegisterMap(c, q, r, std::move(f));
  }

 private:
  static absl::Status ReregisterFailed(const grpc::Status& original, const absl::Status& why) {
    return absl::NotFoundError(absl::StrCat(
        original.error_message(), " (registering the map again failed: ", why.ToString(), ")"));
  }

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

namespace {

// One adapter pair per RPC (the generated methods are overloaded, so they
// cannot be named as member pointers without casts).
#define DPNAV_CLIENT_ADAPTERS(Method)                                                        \
  grpc::Status Method##SyncFn(Stub* s, grpc::ClientContext* c, const v1::Method##Request& q, \
                              v1::Method##Response* r) {                                     \
    return s->Method(c, q, r);                                                               \
  }                                                                                          \
  void Method##AsyncFn(AsyncStub* s, grpc::ClientContext* c, const v1::Method##Request* q,   \
                       v1::Method##Response* r, std::function<void(grpc::Status)> f) {       \
    s->Method(c, q, r, std::move(f));                                                        \
  }
DPNAV_CLIENT_ADAPTERS(PlanPath)
DPNAV_CLIENT_ADAPTERS(PlanPaths)
DPNAV_CLIENT_ADAPTERS(ValidatePath)
DPNAV_CLIENT_ADAPTERS(ListMaps)
DPNAV_CLIENT_ADAPTERS(GetMap)
DPNAV_CLIENT_ADAPTERS(DeleteMap)
DPNAV_CLIENT_ADAPTERS(Ping)
DPNAV_CLIENT_ADAPTERS(RenderPath)
#undef DPNAV_CLIENT_ADAPTERS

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

}  // namespace

absl::StatusOr<std::unique_ptr<Client>> Client::Create(ClientOptions options) {
  if (options.target.empty()) return absl::InvalidArgumentError("empty target");
  if (options.channels < 1 || options.channels > 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("channels must be in [1, 1024], got ", options.channels));
  }
  if (options.default_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("default_deadline must be positive");
  }
  if (options.retry.max_attempts < 1) {
    return absl::InvalidArgumentError("retry.max_attempts must be at least 1");
  }
  if (!(options.retry.backoff_multiplier > 0) ||
      options.retry.initial_backoff <= absl::ZeroDuration() ||
      options.retry.max_backoff <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("retry backoffs and multiplier must be positive");
  }
  if (options.lb_policy != "round_robin" && options.lb_policy != "pick_first") {
    return absl::InvalidArgumentError(
        absl::StrCat("lb_policy must be round_robin or pick_first, got ", options.lb_policy));
  }
  if (options.tls.client_cert_pem.empty() != options.tls.client_key_pem.empty()) {
    return absl::InvalidArgumentError("mutual TLS needs both the client certificate and its key");
  }
  if (options.bearer_token.find_first_of("\r\n") != std::string::npos) {
    return absl::InvalidArgumentError("the bearer token contains a line break");
  }
  auto impl = std::make_shared<Impl>(std::move(options));
  if (absl::Status status = impl->Init(); !status.ok()) return status;
  return std::unique_ptr<Client>(new Client(std::move(impl)));
}

Client::Client(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

Client::~Client() {
  impl_->WaitIdle();
  // A callback may still hold the Impl for the instant after it counted
  // itself out; let it go so the channels close on this thread.
  while (impl_.use_count() > 1) std::this_thread::sleep_for(std::chrono::microseconds(100));
}

const ClientOptions& Client::options() const { return impl_->options(); }
ClientStats Client::stats() const { return impl_->Stats(); }

void Client::RememberMap(const std::string& map_id, v1::RegisterMapRequest request) {
  impl_->Remember(map_id, std::make_shared<const v1::RegisterMapRequest>(std::move(request)));
}

absl::StatusOr<v1::RegisterMapResponse> Client::RegisterMapFile(const std::string& path,
                                                                const v1::PrepareOptions& options,
                                                                const CallOptions& call) {
  absl::StatusOr<v1::Map> map = ReadEncodedMapFile(path);
  if (!map.ok()) return map.status();
  return RegisterMap(*map, options, call);
}

absl::StatusOr<v1::RegisterMapResponse> Client::RegisterMap(const v1::Map& map,
                                                            const v1::PrepareOptions& options,
                                                            const CallOptions& call) {
  v1::RegisterMapRequest request;
  *request.mutable_map() = map;
  *request.mutable_options() = options;
  return RegisterMap(request, call);
}

absl::StatusOr<v1::RegisterMapResponse> Client::RegisterMap(const v1::RegisterMapRequest& request,
                                                            const CallOptions& call) {
  return impl_->RegisterSync(std::make_shared<const v1::RegisterMapRequest>(request),
                             impl_->DeadlineFor(call));
}

absl::StatusOr<v1::PlanPathResponse> Client::PlanPath(const v1::PlanPathRequest& request,
                                                      const CallOptions& call) {
  return impl_->CallSync<v1::PlanPathRequest, v1::PlanPathResponse>(&PlanPathSyncFn, request,
                                                                    impl_->DeadlineFor(call), true);
}

absl::StatusOr<v1::PlanPathsResponse> Client::PlanPaths(const v1::PlanPathsRequest& request,
                                                        const CallOptions& call) {
  return impl_->CallSync<v1::PlanPathsRequest, v1::PlanPathsResponse>(
      &PlanPathsSyncFn, request, impl_->DeadlineFor(call), true);
}

absl::StatusOr<v1::ValidatePathResponse> Client::ValidatePath(
    const v1::ValidatePathRequest& request, const CallOptions& call) {
  return impl_->CallSync<v1::ValidatePathRequest, v1::ValidatePathResponse>(
      &ValidatePathSyncFn, request, impl_->DeadlineFor(call), true);
}

absl::StatusOr<v1::ListMapsResponse> Client::ListMaps(const CallOptions& call) {
  return impl_->CallSync<v1::ListMapsRequest, v1::ListMapsResponse>(
      &ListMapsSyncFn, v1::ListMapsRequest(), impl_->DeadlineFor(call), false);
}

absl::StatusOr<v1::GetMapResponse> Client::GetMap(const std::string& map_id,
                                                  const CallOptions& call) {
  v1::GetMapRequest request;
  request.set_map_id(map_id);
  return impl_->CallSync<v1::GetMapRequest, v1::GetMapResponse>(&GetMapSyncFn, request,
                                                                impl_->DeadlineFor(call), true);
}

absl::StatusOr<v1::DeleteMapResponse> Client::DeleteMap(const std::string& map_id,
                                                        const CallOptions& call) {
  v1::DeleteMapRequest request;
  request.set_map_id(map_id);
  // Forget first: a map being deleted must not be registered again by a
  // concurrent call's NOT_FOUND.
  impl_->Forget(map_id);
  return impl_->CallSync<v1::DeleteMapRequest, v1::DeleteMapResponse>(
      &DeleteMapSyncFn, request, impl_->DeadlineFor(call), false);
}

absl::StatusOr<v1::PingResponse> Client::Ping(const v1::PingRequest& request,
                                              const CallOptions& call) {
  return impl_->CallSync<v1::PingRequest, v1::PingResponse>(&PingSyncFn, request,
                                                            impl_->DeadlineFor(call), false);
}

void Client::PingAsync(v1::PingRequest request, Callback<v1::PingResponse> done,
                       const CallOptions& call) {
  impl_->StartAsync<v1::PingRequest, v1::PingResponse>(&PingAsyncFn, std::move(request),
                                                       impl_->DeadlineFor(call), false,
                                                       Counted(impl_, std::move(done)));
}

absl::StatusOr<v1::RenderPathResponse> Client::RenderPath(const v1::RenderPathRequest& request,
                                                          const CallOptions& call) {
  return impl_->CallSync<v1::RenderPathRequest, v1::RenderPathResponse>(
      &RenderPathSyncFn, request, impl_->DeadlineFor(call), true);
}

void Client::RenderPathAsync(v1::RenderPathRequest request, Callback<v1::RenderPathResponse> done,
                             const CallOptions& call) {
  impl_->StartAsync<v1::RenderPathRequest, v1::RenderPathResponse>(
      &RenderPathAsyncFn, std::move(request), impl_->DeadlineFor(call), true,
      Counted(impl_, std::move(done)));
}

absl::StatusOr<HealthStatus> Client::CheckHealth(const std::string& service,
                                                 const CallOptions& call) {
  return impl_->Health(service, impl_->DeadlineFor(call));
}

void Client::RegisterMapAsync(v1::RegisterMapRequest request,
                              Callback<v1::RegisterMapResponse> done, const CallOptions& call) {
  impl_->RegisterAsync(std::make_shared<const v1::RegisterMapRequest>(std::move(request)),
                       impl_->DeadlineFor(call), Counted(impl_, std::move(done)));
}

void Client::PlanPathAsync(v1::PlanPathRequest request, Callback<v1::PlanPathResponse> done,
                           const CallOptions& call) {
  impl_->StartAsync<v1::PlanPathRequest, v1::PlanPathResponse>(&PlanPathAsyncFn, std::move(request),
                                                               impl_->DeadlineFor(call), true,
                                                               Counted(impl_, std::move(done)));
}

void Client::PlanPathsAsync(v1::PlanPathsRequest request, Callback<v1::PlanPathsResponse> done,
                            const CallOptions& call) {
  impl_->StartAsync<v1::PlanPathsRequest, v1::PlanPathsResponse>(
      &PlanPathsAsyncFn, std::move(request), impl_->DeadlineFor(call), true,
      Counted(impl_, std::move(done)));
}

void Client::ValidatePathAsync(v1::ValidatePathRequest request,
                               Callback<v1::ValidatePathResponse> done, const CallOptions& call) {
  impl_->StartAsync<v1::ValidatePathRequest, v1::ValidatePathResponse>(
      &ValidatePathAsyncFn, std::move(request), impl_->DeadlineFor(call), true,
      Counted(impl_, std::move(done)));
}

void Client::ListMapsAsync(Callback<v1::ListMapsResponse> done, const CallOptions& call) {
  impl_->StartAsync<v1::ListMapsRequest, v1::ListMapsResponse>(
      &ListMapsAsyncFn, v1::ListMapsRequest(), impl_->DeadlineFor(call), false,
      Counted(impl_, std::move(done)));
}

void Client::GetMapAsync(std::string map_id, Callback<v1::GetMapResponse> done,
                         const CallOptions& call) {
  v1::GetMapRequest request;
  request.set_map_id(std::move(map_id));
  impl_->StartAsync<v1::GetMapRequest, v1::GetMapResponse>(&GetMapAsyncFn, std::move(request),
                                                           impl_->DeadlineFor(call), true,
                                                           Counted(impl_, std::move(done)));
}

void Client::DeleteMapAsync(std::string map_id, Callback<v1::DeleteMapResponse> done,
                            const CallOptions& call) {
  impl_->Forget(map_id);
  v1::DeleteMapRequest request;
  request.set_map_id(std::move(map_id));
  impl_->StartAsync<v1::DeleteMapRequest, v1::DeleteMapResponse>(
      &DeleteMapAsyncFn, std::move(request), impl_->DeadlineFor(call), false,
      Counted(impl_, std::move(done)));
}

std::future<absl::StatusOr<v1::PlanPathResponse>> Client::PlanPathFuture(
    v1::PlanPathRequest request, const CallOptions& call) {
  auto promise = std::make_shared<std::promise<absl::StatusOr<v1::PlanPathResponse>>>();
  auto future = promise->get_future();
  PlanPathAsync(
      std::move(request),
      [promise](absl::StatusOr<v1::PlanPathResponse> r) { promise->set_value(std::move(r)); },
      call);
  return future;
}

std::future<absl::StatusOr<v1::PlanPathsResponse>> Client::PlanPathsFuture(
    v1::PlanPathsRequest request, const CallOptions& call) {
  auto promise = std::make_shared<std::promise<absl::StatusOr<v1::PlanPathsResponse>>>();
  auto future = promise->get_future();
  PlanPathsAsync(
      std::move(request),
      [promise](absl::StatusOr<v1::PlanPathsResponse> r) { promise->set_value(std::move(r)); },
      call);
  return future;
}

}  // namespace dpnav
