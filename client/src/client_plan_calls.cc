// dpnav::Client's planning calls: PlanPath, PlanPaths, ValidatePath and
// RenderPath, blocking, asynchronous and as futures. All are idempotent and
// re-register a remembered map a server does not know (client_internal.h).
#include <future>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client_internal.h"
#include "dpnav/client.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav {

using client_internal::Counted;
using client_internal::PlanPathAsyncFn;
using client_internal::PlanPathsAsyncFn;
using client_internal::PlanPathsSyncFn;
using client_internal::PlanPathSyncFn;
using client_internal::RenderPathAsyncFn;
using client_internal::RenderPathSyncFn;
using client_internal::ValidatePathAsyncFn;
using client_internal::ValidatePathSyncFn;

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
