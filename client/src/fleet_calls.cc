// dpnav::Client's fleet calls. PlanFleet, blocking and asynchronous, is
// idempotent (planning changes nothing on the server), so retried like
// PlanPath, and it re-registers a remembered map a server does not know
// (client_internal.h). ReleasePath is neither.
#include <algorithm>
#include <string>
#include <utility>

#include "absl/status/statusor.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client_internal.h"
#include "dpnav/client.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav {
namespace {

// The server's default planning time (server/fleet_service.h) and the room
// the answer needs after it.
constexpr absl::Duration kServerDefaultTimeLimit = absl::Seconds(10);
constexpr absl::Duration kAnswerRoom = absl::Seconds(5);

// A fleet plans until its time limit: the call's deadline must leave it that
// long, whatever the client's default deadline.
CallOptions FleetCallOptions(const v1::PlanFleetRequest& request, const ClientOptions& options,
                             const CallOptions& call) {
  if (call.timeout > absl::ZeroDuration()) return call;
  const absl::Duration limit = request.time_limit_s() > 0
                                   ? absl::Seconds(std::min(request.time_limit_s(), 1e6))
                                   : kServerDefaultTimeLimit;
  CallOptions out = call;
  out.timeout = std::max(options.default_deadline, limit + kAnswerRoom);
  return out;
}

}  // namespace

absl::StatusOr<v1::PlanFleetResponse> Client::PlanFleet(const v1::PlanFleetRequest& request,
                                                        const CallOptions& call) {
  const CallOptions fleet_call = FleetCallOptions(request, impl_->options(), call);
  return impl_->CallSync<v1::PlanFleetRequest, v1::PlanFleetResponse>(
      &client_internal::PlanFleetSyncFn, request, impl_->DeadlineFor(fleet_call), true);
}

absl::StatusOr<v1::ReleasePathResponse> Client::ReleasePath(const std::string& map_id,
                                                            const std::string& reservation_id,
                                                            const CallOptions& call) {
  v1::ReleasePathRequest request;
  request.set_map_id(map_id);
  request.set_reservation_id(reservation_id);
  return impl_->CallSync<v1::ReleasePathRequest, v1::ReleasePathResponse>(
      &client_internal::ReleasePathSyncFn, request, impl_->DeadlineFor(call), false);
}

void Client::PlanFleetAsync(v1::PlanFleetRequest request, Callback<v1::PlanFleetResponse> done,
                            const CallOptions& call) {
  const CallOptions fleet_call = FleetCallOptions(request, impl_->options(), call);
  impl_->StartAsync<v1::PlanFleetRequest, v1::PlanFleetResponse>(
      &client_internal::PlanFleetAsyncFn, std::move(request), impl_->DeadlineFor(fleet_call), true,
      client_internal::Counted(impl_, std::move(done)));
}

}  // namespace dpnav
