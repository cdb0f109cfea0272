// dpnav::Client: creating it (the options checked), its lifetime (the
// destructor waits for calls in flight), and the map calls (RegisterMap,
// ListMaps, GetMap, DeleteMap), Ping and the health check. The planning
// calls are in client_plan_calls.cc, the plumbing in client_impl.cc.
#include "dpnav/client.h"

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "client_internal.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav {

using client_internal::Counted;
using client_internal::DeleteMapAsyncFn;
using client_internal::DeleteMapSyncFn;
using client_internal::GetMapAsyncFn;
using client_internal::GetMapSyncFn;
using client_internal::ListMapsAsyncFn;
using client_internal::ListMapsSyncFn;
using client_internal::PingAsyncFn;
using client_internal::PingSyncFn;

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

absl::StatusOr<HealthStatus> Client::CheckHealth(const std::string& service,
                                                 const CallOptions& call) {
  return impl_->Health(service, impl_->DeadlineFor(call));
}

void Client::RegisterMapAsync(v1::RegisterMapRequest request,
                              Callback<v1::RegisterMapResponse> done, const CallOptions& call) {
  impl_->RegisterAsync(std::make_shared<const v1::RegisterMapRequest>(std::move(request)),
                       impl_->DeadlineFor(call), Counted(impl_, std::move(done)));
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

}  // namespace dpnav
