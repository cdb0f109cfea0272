// Client::Impl's plumbing (client_internal.h): the channels and their
// service config, deadlines and metadata, the reconnect attempt, the count of
// calls in flight, the remembered registrations and the re-registration of
// maps a server does not know, and the health check.
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "client_internal.h"
#include "dpnav/client.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace dpnav {

using client_internal::ToAbsl;

absl::Status Client::Impl::Init() {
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

Client::Impl::Deadline Client::Impl::DeadlineFor(const CallOptions& call) const {
  absl::Duration timeout =
      call.timeout > absl::ZeroDuration() ? call.timeout : options_.default_deadline;
  return absl::Now() + timeout;
}

void Client::Impl::Configure(grpc::ClientContext* ctx, Deadline deadline,
                             bool wait_for_ready) const {
  ctx->set_deadline(absl::ToChronoTime(deadline));
  if (!options_.bearer_token.empty()) {
    ctx->AddMetadata("authorization", absl::StrCat("Bearer ", options_.bearer_token));
  }
  if (options_.wait_for_ready || wait_for_ready) ctx->set_wait_for_ready(true);
}

std::optional<Client::Impl::Deadline> Client::Impl::ReconnectUntilIdempotent(
    const grpc::Status& status, Deadline deadline) const {
  if (status.error_code() != grpc::StatusCode::UNAVAILABLE || options_.wait_for_ready ||
      options_.reconnect_wait <= absl::ZeroDuration() ||
      !answered_.load(std::memory_order_relaxed)) {
    return std::nullopt;
  }
  const Deadline until = std::min(deadline, absl::Now() + options_.reconnect_wait);
  if (until <= absl::Now()) return std::nullopt;
  return until;
}

grpc::Status Client::Impl::AfterReconnect(const grpc::Status& original, const grpc::Status& attempt,
                                          Deadline until, Deadline deadline) const {
  if (attempt.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED && until < deadline) {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                        absl::StrCat(original.error_message(), " (no server reachable within ",
                                     absl::FormatDuration(options_.reconnect_wait), ")"));
  }
  return attempt;
}

void Client::Impl::NoteAnswer(const grpc::Status& status) {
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

void Client::Impl::BeginCall() {
  started_.fetch_add(1, std::memory_order_relaxed);
  absl::MutexLock lock(&flight_mu_);
  ++in_flight_;
}

void Client::Impl::EndCall() {
  absl::MutexLock lock(&flight_mu_);
  --in_flight_;
}

void Client::Impl::WaitIdle() {
  absl::MutexLock lock(&flight_mu_);
  flight_mu_.Await(absl::Condition(
      +[](int64_t* n) { return *n == 0; }, &in_flight_));
}

void Client::Impl::Remember(const std::string& id,
                            std::shared_ptr<const v1::RegisterMapRequest> request) {
  absl::MutexLock lock(&maps_mu_);
  registered_[id] = std::move(request);
}

void Client::Impl::Forget(const std::string& id) {
  absl::MutexLock lock(&maps_mu_);
  registered_.erase(id);
}

std::shared_ptr<const v1::RegisterMapRequest> Client::Impl::Lookup(const std::string& id) {
  absl::MutexLock lock(&maps_mu_);
  auto it = registered_.find(id);
  return it == registered_.end() ? nullptr : it->second;
}

bool Client::Impl::ShouldReregister(const grpc::Status& status, const std::string* map_id) {
  return options_.reregister_on_not_found && map_id != nullptr &&
         status.error_code() == grpc::StatusCode::NOT_FOUND && Lookup(*map_id) != nullptr;
}

ClientStats Client::Impl::Stats() {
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

absl::StatusOr<v1::RegisterMapResponse> Client::Impl::RegisterSync(
    std::shared_ptr<const v1::RegisterMapRequest> request, Deadline deadline) {
  auto response = CallSync<v1::RegisterMapRequest, v1::RegisterMapResponse>(
      &client_internal::RegisterMapSyncFn, *request, deadline, false);
  if (response.ok()) Remember(response->map_id(), std::move(request));
  return response;
}

absl::StatusOr<std::string> Client::Impl::ReregisterSync(const std::string& id, Deadline deadline) {
  auto request = Lookup(id);
  if (request == nullptr) return absl::NotFoundError("map not remembered");
  reregistrations_.fetch_add(1, std::memory_order_relaxed);
  auto response = RegisterSync(request, deadline);
  if (!response.ok()) return response.status();
  return response->map_id();
}

void Client::Impl::RegisterAsync(std::shared_ptr<const v1::RegisterMapRequest> request,
                                 Deadline deadline, Callback<v1::RegisterMapResponse> done) {
  auto self = shared_from_this();
  StartAsync<v1::RegisterMapRequest, v1::RegisterMapResponse>(
      &client_internal::RegisterMapAsyncFn, *request, deadline, false,
      [self, request, done = std::move(done)](absl::StatusOr<v1::RegisterMapResponse> r) {
        if (r.ok()) self->Remember(r->map_id(), request);
        done(std::move(r));
      });
}

void Client::Impl::ReregisterAsync(const std::string& id, Deadline deadline,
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

absl::StatusOr<HealthStatus> Client::Impl::Health(const std::string& service, Deadline deadline) {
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

absl::Status Client::Impl::ReregisterFailed(const grpc::Status& original, const absl::Status& why) {
  return absl::NotFoundError(absl::StrCat(
      original.error_message(), " (registering the map again failed: ", why.ToString(), ")"));
}

}  // namespace dpnav
