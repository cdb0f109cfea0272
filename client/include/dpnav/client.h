// dpnav::Client: the C++ client of the dpnav.v1.PathPlanner service.
//
// One Client owns one or more gRPC channels to a target and the stubs on them,
// and wraps every RPC with a deadline (always), the bearer token, retries of
// idempotent calls on UNAVAILABLE, on a CANCELLED the server sent and on a
// full queue's RESOURCE_EXHAUSTED after the server's pushback (gRPC's own
// retry policy, set in the channel's service config), one more attempt
// that waits for a server to come back (ClientOptions::reconnect_wait) and a
// one-time re-registration when a server answers NOT_FOUND for a map this client
// registered (a server restarted without a store, or a replica that never
// saw the map).
//
//   dpnav::ClientOptions options;
//   options.target = "127.0.0.1:50051";
//   auto client = dpnav::Client::Create(options);
//   auto reg = (*client)->RegisterMapFile("world.json");
//   dpnav::v1::PlanPathRequest req;
//   req.set_map_id(reg->map_id()); ...
//   auto path = (*client)->PlanPath(req);
//
// Thread safety: a Client is thread-safe. Every method may be called from any
// number of threads at once; async callbacks run on gRPC's threads and must
// not block for long (do not call the blocking methods from inside one).
// Destroying a Client waits for its outstanding async calls to finish (their
// deadlines bound the wait); do not destroy it from inside one of its
// callbacks.
#ifndef DPNAV_CLIENT_CLIENT_H_
#define DPNAV_CLIENT_CLIENT_H_

#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav {

// Transport security. With `enabled` false the channel is plaintext.
struct TlsOptions {
  bool enabled = false;
  // PEM roots that sign the server's certificate; empty: the system roots.
  std::string root_ca_pem;
  // Mutual TLS: this client's certificate chain and private key (both or
  // neither).
  std::string client_cert_pem;
  std::string client_key_pem;
  // The name checked against the server's certificate instead of the
  // target's host name (e.g. "localhost" when dialling 127.0.0.1).
  std::string server_name_override;

  // Reads the PEM files (an empty path leaves its field empty) and sets
  // `enabled`. NOT_FOUND / INVALID_ARGUMENT on a missing or unreadable file.
  static absl::StatusOr<TlsOptions> FromFiles(const std::string& root_ca_path,
                                              const std::string& client_cert_path = "",
                                              const std::string& client_key_path = "");
};

// gRPC's retry policy for the idempotent methods (PlanPath, PlanPaths,
// ValidatePath, GetMap, ListMaps, Ping, RenderPath, RegisterMap: ids are
// content hashes, so a repeated registration is harmless). DeleteMap is never
// retried.
struct RetryOptions {
  // Attempts in all, including the first; gRPC caps this at 5. 1 disables.
  int max_attempts = 5;
  absl::Duration initial_backoff = absl::Milliseconds(50);
  absl::Duration max_backoff = absl::Seconds(1);
  double backoff_multiplier = 2.0;
};

struct ClientOptions {
  // "host:port", "dns:///name:port" or "ipv4:a:p,b:q" (any gRPC target URI).
  std::string target = "127.0.0.1:50051";
  // Load balancing across the target's addresses: "round_robin" (default)
  // or "pick_first".
  std::string lb_policy = "round_robin";
  TlsOptions tls;
  // When set, every call carries `authorization: Bearer <token>`.
  std::string bearer_token;
  // The deadline of a call whose CallOptions leave it unset. Every call has
  // a deadline.
  absl::Duration default_deadline = absl::Seconds(30);
  RetryOptions retry;
  // Queue calls while the channel is not ready instead of failing them at
  // once (bounded by the call's deadline). Helps across a server restart.
  bool wait_for_ready = false;
  // Once a server has answered this client, an idempotent call that still
  // fails with UNAVAILABLE after the retries (the server went away, e.g. it
  // is restarting) is sent once more with wait_for_ready: it goes through as
  // soon as a server accepts connections, waiting at most this long (never
  // past the call's deadline); otherwise the UNAVAILABLE is returned. Zero:
  // no such attempt. (A target that never answered fails without it.)
  absl::Duration reconnect_wait = absl::Seconds(2);
  // Separate connections (channels) that calls are spread over, round robin.
  int channels = 1;
  // Channels of Clients with different tags never share a connection (the
  // load tester gives each of its clients its own tag).
  int channel_tag = 0;
  // Re-register a map this client registered when a server answers
  // NOT_FOUND for it, then retry the call once.
  bool reregister_on_not_found = true;
  // Largest reply accepted (GetMap/PlanPaths replies can be large).
  int max_receive_message_bytes = 64 << 20;
  // Upper bound of gRPC's reconnect backoff, so a restarted server is found
  // again quickly.
  absl::Duration max_reconnect_backoff = absl::Seconds(1);
};

struct CallOptions {
  // Zero: ClientOptions::default_deadline. A re-registration and its retry
  // share the one deadline of the call.
  absl::Duration timeout = absl::ZeroDuration();
};

enum class HealthStatus { kUnknown, kServing, kNotServing, kServiceUnknown };
const char* HealthStatusName(HealthStatus status);

// Counters of one Client (a snapshot).
struct ClientStats {
  int64_t calls_started = 0;    // Async calls (blocking ones are not counted).
  int64_t in_flight = 0;        // Async calls whose callback has not returned.
  int64_t reregistrations = 0;  // RegisterMap calls made after a NOT_FOUND.
  int64_t remembered_maps = 0;
};

class Client {
 public:
  template <typename T>
  using Callback = std::function<void(absl::StatusOr<T>)>;

  // Validates the options and creates the channels (connecting lazily).
  static absl::StatusOr<std::unique_ptr<Client>> Create(ClientOptions options);

  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  ~Client();

  // Blocking calls. gRPC failures come back as absl::Status with the same
  // code and message.

  // Reads a map file (.json rectangle world, .map MovingAI grid, .yaml ROS
  // map plus the image it names) and registers it as a dpnav.v1.EncodedMap;
  // the server decodes it. The map's name is the file's stem.
  absl::StatusOr<v1::RegisterMapResponse> RegisterMapFile(const std::string& path,
                                                          const v1::PrepareOptions& options = {},
                                                          const CallOptions& call = {});
  absl::StatusOr<v1::RegisterMapResponse> RegisterMap(const v1::Map& map,
                                                      const v1::PrepareOptions& options = {},
                                                      const CallOptions& call = {});
  absl::StatusOr<v1::RegisterMapResponse> RegisterMap(const v1::RegisterMapRequest& request,
                                                      const CallOptions& call = {});
  absl::StatusOr<v1::PlanPathResponse> PlanPath(const v1::PlanPathRequest& request,
                                                const CallOptions& call = {});
  absl::StatusOr<v1::PlanPathsResponse> PlanPaths(const v1::PlanPathsRequest& request,
                                                  const CallOptions& call = {});
  absl::StatusOr<v1::ValidatePathResponse> ValidatePath(const v1::ValidatePathRequest& request,
                                                        const CallOptions& call = {});
  absl::StatusOr<v1::ListMapsResponse> ListMaps(const CallOptions& call = {});
  absl::StatusOr<v1::GetMapResponse> GetMap(const std::string& map_id,
                                            const CallOptions& call = {});
  // Also forgets the map, so it is not registered again later.
  absl::StatusOr<v1::DeleteMapResponse> DeleteMap(const std::string& map_id,
                                                  const CallOptions& call = {});
  // An empty round trip (the floor of every call's cost); retried like the
  // idempotent calls.
  absl::StatusOr<v1::PingResponse> Ping(const v1::PingRequest& request = {},
                                        const CallOptions& call = {});
  // A picture (SVG or PNG bytes in `image`) of a registered map and the
  // paths planned on it (dpnav.v1.RenderPathRequest); retried like the
  // idempotent calls, and re-registers a remembered map on NOT_FOUND. Large
  // pictures: mind max_receive_message_bytes.
  absl::StatusOr<v1::RenderPathResponse> RenderPath(const v1::RenderPathRequest& request,
                                                    const CallOptions& call = {});
  // Conflict-free timed paths for a fleet (dpnav.v1.PlanFleetRequest);
  // retried like the idempotent calls, and re-registers a remembered map on
  // NOT_FOUND. Without call.timeout the deadline is the request's time limit
  // (0: the server's 10 s) plus 5 s, or default_deadline when longer
  // (client/src/fleet_calls.cc).
  absl::StatusOr<v1::PlanFleetResponse> PlanFleet(const v1::PlanFleetRequest& request,
                                                  const CallOptions& call = {});
  // Ends a reservation (a PlanPath with `reserve` answered its id). Not
  // retried (a second release is NOT_FOUND), never re-registers.
  absl::StatusOr<v1::ReleasePathResponse> ReleasePath(const std::string& map_id,
                                                      const std::string& reservation_id,
                                                      const CallOptions& call = {});
  // grpc.health.v1.Health/Check for `service` ("" = the whole server).
  absl::StatusOr<HealthStatus> CheckHealth(const std::string& service = "",
                                           const CallOptions& call = {});

  // Asynchronous calls: return at once; `done` runs exactly once, on a gRPC
  // thread, with the result. Hundreds may be in flight on one channel.
  void RegisterMapAsync(v1::RegisterMapRequest request, Callback<v1::RegisterMapResponse> done,
                        const CallOptions& call = {});
  void PlanPathAsync(v1::PlanPathRequest request, Callback<v1::PlanPathResponse> done,
                     const CallOptions& call = {});
  void PlanPathsAsync(v1::PlanPathsRequest request, Callback<v1::PlanPathsResponse> done,
                      const CallOptions& call = {});
  void ValidatePathAsync(v1::ValidatePathRequest request, Callback<v1::ValidatePathResponse> done,
                         const CallOptions& call = {});
  void ListMapsAsync(Callback<v1::ListMapsResponse> done, const CallOptions& call = {});
  void GetMapAsync(std::string map_id, Callback<v1::GetMapResponse> done,
                   const CallOptions& call = {});
  void DeleteMapAsync(std::string map_id, Callback<v1::DeleteMapResponse> done,
                      const CallOptions& call = {});
  void PingAsync(v1::PingRequest request, Callback<v1::PingResponse> done,
                 const CallOptions& call = {});
  void RenderPathAsync(v1::RenderPathRequest request, Callback<v1::RenderPathResponse> done,
                       const CallOptions& call = {});
  void PlanFleetAsync(v1::PlanFleetRequest request, Callback<v1::PlanFleetResponse> done,
                      const CallOptions& call = {});

  // Futures over the async calls (for code that prefers waiting on a handle).
  std::future<absl::StatusOr<v1::PlanPathResponse>> PlanPathFuture(v1::PlanPathRequest request,
                                                                   const CallOptions& call = {});
  std::future<absl::StatusOr<v1::PlanPathsResponse>> PlanPathsFuture(v1::PlanPathsRequest request,
                                                                     const CallOptions& call = {});

  // Remembers `request` as the registration of `map_id` (used after a
  // registration made elsewhere, e.g. by another process).
  void RememberMap(const std::string& map_id, v1::RegisterMapRequest request);

  ClientStats stats() const;
  const ClientOptions& options() const;

  class Impl;

 private:
  explicit Client(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

// Live maps (client/src/live_maps.cc): UpdateMap and the WatchMap stream, on
// a channel of their own made from the same ClientOptions (target, TLS,
// bearer token, default deadline, receive size). UpdateMap is not retried
// (a version with a time to live would get a second expiry). Thread-safe.
class LiveMapClient {
 public:
  static absl::StatusOr<std::unique_ptr<LiveMapClient>> Create(const ClientOptions& options);
  ~LiveMapClient();

  absl::StatusOr<v1::UpdateMapResponse> UpdateMap(const v1::UpdateMapRequest& request,
                                                  const CallOptions& call = {});
  // Watches `map_id`: calls `on_event` (on this thread) for each event, the
  // first being KIND_WATCHING, until it returns false (OK), `timeout` passes
  // (DEADLINE_EXCEEDED), CancelWatches() is called (CANCELLED) or the stream
  // ends (its status).
  absl::Status WatchMap(const std::string& map_id,
                        const std::function<bool(const v1::WatchMapEvent&)>& on_event,
                        absl::Duration timeout);
  // Ends every WatchMap in progress (from any thread).
  void CancelWatches();

  class Impl;

 private:
  explicit LiveMapClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Reads a map file into a dpnav.v1.Map holding an EncodedMap (see
// RegisterMapFile). INVALID_ARGUMENT for an unknown extension or a YAML file
// without `image`, NOT_FOUND for a missing file.
absl::StatusOr<v1::Map> ReadEncodedMapFile(const std::string& path);

// "dp_plus", "dp", "skeleton", "visibility" (the names `dpnav plan-batch`
// takes) to the API's enum; INVALID_ARGUMENT otherwise.
// Derived from dpnav.v1.Planner's value names, so a planner added to the
// proto needs no edit here.
absl::StatusOr<v1::Planner> PlannerFromName(const std::string& name);
// The inverse: "dp_plus" for PLANNER_DP_PLUS; "" for PLANNER_UNSPECIFIED or
// an unknown number.
std::string PlannerName(v1::Planner planner);
// "OK", "NO_PATH", ... (the names `dpnav plan-batch` prints).
std::string OutcomeName(v1::PlanOutcome outcome);

// The service config JSON the Client installs on its channels (exposed for
// tests and for other gRPC clients that want the same policy).
std::string ServiceConfigJson(const ClientOptions& options);

}  // namespace dpnav

#endif  // DPNAV_CLIENT_CLIENT_H_
