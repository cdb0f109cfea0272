// dpnav::server::Server: one dpnav-server instance, in-process. Owns the
// gRPC server (PathPlanner, grpc.health.v1, reflection), the planning and
// admin pools, the registry and store, metrics and the request recorder.
// main.cc wraps it with flags and signals; tests run it directly.
//
// Lifecycle: Listen() binds and starts answering (health NOT_SERVING, RPCs
// UNAVAILABLE); LoadStore() reads the store and turns SERVING; Start() does
// both. BeginShutdown() turns NOT_SERVING and refuses new calls
// (UNAVAILABLE); Shutdown() also stops gRPC, lets in-flight and queued calls
// finish within `shutdown_grace` (then cancels the rest) and stops the pools.
//
// Thread-safe: Shutdown() may be called from any thread (e.g. a signal
// thread) while RPCs run; the accessors may be called at any time after
// Listen().
#ifndef DPNAV_SERVER_SERVER_H_
#define DPNAV_SERVER_SERVER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "core/planning/map.h"
#include "server/map_registry.h"
#include "server/map_store.h"
#include "server/map_watch.h"
#include "server/metrics.h"
#include "server/metrics_http.h"
#include "server/planner_service.h"
#include "server/reflection_v1.h"
#include "server/request_recorder.h"
#include "server/worker_pool.h"

namespace grpc {
class Server;
}

namespace dpnav::server {

struct ServerOptions {
  std::string listen = "127.0.0.1";  // Host or IP; "0.0.0.0" / "[::]" for all.
  int port = 50051;                  // 0: pick a free port (see Server::port()).
  std::string map_store;             // Empty: maps live in memory only.
  size_t cache_bytes = size_t{1} << 30;
  int workers = 0;        // 0: one per hardware thread.
  size_t queue = 64;      // Planning jobs waiting for a worker.
  int admin_workers = 2;  // Registration / map administration threads.
  size_t admin_queue = 64;
  absl::Duration shutdown_grace = absl::Seconds(10);
  int metrics_port = -1;  // -1: off; 0: pick a free port.
  std::string record_path;
  int max_batch = 1000;
  int max_message_bytes = 64 << 20;
  // HTTP/2 streams one connection may have open at once. gRPC's default is
  // unbounded, so a client keeping 10^4 calls in flight makes the server hold
  // ~45 KiB each; with a cap the excess waits in the client's transport.
  int max_concurrent_streams = 256;
  int64_t max_map_cells = kMaxRasterCells;
  size_t max_path_points = 100000;
  std::string auth_token;
  // With auth_token: every PathPlanner RPC needs it, not only the mutating
  // ones (RegisterMap, DeleteMap). Health and reflection stay open.
  bool auth_all_rpcs = false;
  // PEM files. cert + key enable TLS; client_ca also requires and verifies
  // client certificates (mutual TLS).
  std::string tls_cert;
  std::string tls_key;
  std::string tls_client_ca;
  // WatchMap: how often the shared store is polled for versions made and
  // maps removed through other replicas, and for expiries.
  absl::Duration watch_poll_interval = absl::Milliseconds(200);
};

class Server {
 public:
  explicit Server(ServerOptions options);
  ~Server();  // Shutdown().
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  absl::Status Listen();
  absl::Status LoadStore();
  absl::Status Start();

  void BeginShutdown();
  void Shutdown();
  // Blocks until Shutdown() has finished.
  void Wait();

  int port() const { return port_; }
  int metrics_port() const;
  // "127.0.0.1:50051" (host as given, port as bound), for clients.
  std::string address() const;
  const ServerOptions& options() const { return options_; }

  MapRegistry& registry() { return *registry_; }
  MapWatchHub& watch() { return *watch_; }
  WorkerPool& plan_pool() { return *plan_pool_; }
  WorkerPool& admin_pool() { return *admin_pool_; }
  Metrics& metrics() { return metrics_; }
  RequestRecorder* recorder() { return recorder_.get(); }

 private:
  void SetServing(bool serving);
  void AddCollectors();

  const ServerOptions options_;
  Metrics metrics_;
  std::unique_ptr<MapStore> store_;
  std::unique_ptr<MapWatchHub> watch_;  // Before registry_: the registry reports to it.
  std::unique_ptr<MapRegistry> registry_;
  std::unique_ptr<WorkerPool> plan_pool_;
  std::unique_ptr<WorkerPool> admin_pool_;
  std::unique_ptr<RequestRecorder> recorder_;
  std::unique_ptr<PlannerService> service_;
  std::unique_ptr<ReflectionV1Service> reflection_v1_;
  std::unique_ptr<grpc::Server> grpc_server_;
  std::unique_ptr<MetricsHttpServer> metrics_http_;
  int port_ = 0;

  absl::Mutex mu_;
  bool shut_down_ ABSL_GUARDED_BY(mu_) = false;
  bool shutting_down_ ABSL_GUARDED_BY(mu_) = false;
};

// Normalizes a listen host and port to a gRPC address ("[::]:50051").
std::string ListenAddress(const std::string& host, int port);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_SERVER_H_
