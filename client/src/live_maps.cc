// dpnav::LiveMapClient: UpdateMap and WatchMap (see client.h).
#include <chrono>
#include <memory>
#include <string>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "dpnav/client.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpcpp/grpcpp.h"

namespace dpnav {
namespace {

absl::Status FromGrpc(const grpc::Status& s) {
  if (s.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()), s.error_message());
}

std::shared_ptr<grpc::ChannelCredentials> Credentials(const TlsOptions& tls) {
  if (!tls.enabled) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = tls.root_ca_pem;
  ssl.pem_private_key = tls.client_key_pem;
  ssl.pem_cert_chain = tls.client_cert_pem;
  return grpc::SslCredentials(ssl);
}

}  // namespace

class LiveMapClient::Impl {
 public:
  explicit Impl(const ClientOptions& options) : options_(options) {
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(options.max_receive_message_bytes);
    if (!options.tls.server_name_override.empty()) {
      args.SetSslTargetNameOverride(options.tls.server_name_override);
    }
    if (!options.lb_policy.empty()) args.SetLoadBalancingPolicyName(options.lb_policy);
    stub_ = v1::PathPlanner::NewStub(
        grpc::CreateCustomChannel(options.target, Credentials(options.tls), args));
  }

  void Prepare(grpc::ClientContext* ctx, absl::Duration timeout) const {
    ctx->set_deadline(absl::ToChronoTime(absl::Now() + timeout));
    if (!options_.bearer_token.empty()) {
      ctx->AddMetadata("authorization", absl::StrCat("Bearer ", options_.bearer_token));
    }
  }

  absl::Duration TimeoutOf(const CallOptions& call) const {
    return call.timeout > absl::ZeroDuration() ? call.timeout : options_.default_deadline;
  }

  const ClientOptions options_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
  absl::Mutex mu_;
  absl::flat_hash_set<grpc::ClientContext*> watches_ ABSL_GUARDED_BY(mu_);
  bool cancelled_ ABSL_GUARDED_BY(mu_) = false;
};

absl::StatusOr<std::unique_ptr<LiveMapClient>> LiveMapClient::Create(const ClientOptions& options) {
  if (options.target.empty()) return absl::InvalidArgumentError("empty target");
  return std::unique_ptr<LiveMapClient>(new LiveMapClient(std::make_unique<Impl>(options)));
}

LiveMapClient::LiveMapClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LiveMapClient::~LiveMapClient() = default;

absl::StatusOr<v1::UpdateMapResponse> LiveMapClient::UpdateMap(const v1::UpdateMapRequest& request,
                                                               const CallOptions& call) {
  grpc::ClientContext ctx;
  impl_->Prepare(&ctx, impl_->TimeoutOf(call));
  v1::UpdateMapResponse response;
  const grpc::Status s = impl_->stub_->UpdateMap(&ctx, request, &response);
  if (!s.ok()) return FromGrpc(s);
  return response;
}

absl::Status LiveMapClient::WatchMap(const std::string& map_id,
                                     const std::function<bool(const v1::WatchMapEvent&)>& on_event,
                                     absl::Duration timeout) {
  grpc::ClientContext ctx;
  impl_->Prepare(&ctx, timeout);
  {
    absl::MutexLock lock(&impl_->mu_);
    if (impl_->cancelled_) return absl::CancelledError("watches were cancelled");
    impl_->watches_.insert(&ctx);
  }
  v1::WatchMapRequest request;
  request.set_map_id(map_id);
  auto reader = impl_->stub_->WatchMap(&ctx, request);
  v1::WatchMapEvent event;
  bool stopped = false;
  while (reader->Read(&event)) {
    if (!on_event(event)) {
      stopped = true;
      ctx.TryCancel();
      break;
    }
  }
  const grpc::Status s = reader->Finish();
  {
    absl::MutexLock lock(&impl_->mu_);
    impl_->watches_.erase(&ctx);
  }
  if (stopped) return absl::OkStatus();
  return FromGrpc(s);
}

void LiveMapClient::CancelWatches() {
  absl::MutexLock lock(&impl_->mu_);
  impl_->cancelled_ = true;
  for (grpc::ClientContext* ctx : impl_->watches_) ctx->TryCancel();
}

}  // namespace dpnav
