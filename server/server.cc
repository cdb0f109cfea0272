#include "server/server.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "grpcpp/ext/proto_server_reflection_plugin.h"
#include "grpcpp/health_check_service_interface.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"
#include "spdlog/spdlog.h"

namespace dpnav::server {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& path, absl::string_view flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(flag, ": cannot read ", path));
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().empty())
    return absl::InvalidArgumentError(absl::StrCat(flag, ": ", path, " is empty"));
  return text.str();
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeCredentials(const ServerOptions& o) {
  if (o.tls_cert.empty() && o.tls_key.empty()) {
    if (!o.tls_client_ca.empty()) {
      return absl::InvalidArgumentError("--tls-client-ca needs --tls-cert and --tls-key");
    }
    return grpc::InsecureServerCredentials();
  }
  if (o.tls_cert.empty() || o.tls_key.empty()) {
    return absl::InvalidArgumentError("TLS needs both --tls-cert and --tls-key");
  }
  auto cert = ReadPem(o.tls_cert, "--tls-cert");
  if (!cert.ok()) return cert.status();
  auto key = ReadPem(o.tls_key, "--tls-key");
  if (!key.ok()) return key.status();
  grpc::SslServerCredentialsOptions ssl;
  ssl.pem_key_cert_pairs.push_back({*key, *cert});
  if (!o.tls_client_ca.empty()) {
    auto ca = ReadPem(o.tls_client_ca, "--tls-client-ca");
    if (!ca.ok()) return ca.status();
    ssl.pem_root_certs = *ca;
    ssl.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(ssl);
}

absl::Status CheckOptions(const ServerOptions& o) {
  if (o.port < 0 || o.port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("--port must be 0..65535 (got ", o.port, ")"));
  }
  if (o.metrics_port < -1 || o.metrics_port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics-port must be 0..65535 (got ", o.metrics_port, ")"));
  }
  if (o.workers < 0) return absl::InvalidArgumentError("--workers must be >= 0");
  if (o.max_batch < 1) return absl::InvalidArgumentError("--max-batch must be >= 1");
  if (o.max_message_bytes < 1024) {
    return absl::InvalidArgumentError("--max-message-bytes must be >= 1024");
  }
  if (o.max_map_cells < 1) return absl::InvalidArgumentError("--max-map-cells must be >= 1");
  if (o.shutdown_grace < absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--shutdown-grace must be >= 0");
  }
  if (o.listen.empty()) return absl::InvalidArgumentError("--listen is empty");
  return absl::OkStatus();
}

// The service's dependencies that come from the options alone (auth and
// limits); Listen() adds the registry, pools, metrics and recorder.
PlannerService::Deps DepsFromOptions(const ServerOptions& o) {
  PlannerService::Deps deps;
  deps.auth_token = o.auth_token;
  deps.auth_all_rpcs = o.auth_all_rpcs;
  deps.limits.max_batch = o.max_batch;
  deps.limits.max_path_points = o.max_path_points;
  deps.limits.map.max_cells = o.max_map_cells;
  return deps;
}

// The gRPC server on `address` with `services`, health checking and
// reflection, started; *port gets the bound port (0 when binding failed).
std::unique_ptr<grpc::Server> BuildGrpcServer(const ServerOptions& o, const std::string& address,
                                              const std::shared_ptr<grpc::ServerCredentials>& creds,
                                              const std::vector<grpc::Service*>& services,
                                              int* port) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(address, creds, port);
  for (grpc::Service* service : services) builder.RegisterService(service);
  builder.SetMaxReceiveMessageSize(o.max_message_bytes);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, o.max_concurrent_streams);
  // gRPC sets SO_REUSEPORT by default, which lets a second server bind a port
  // one already serves and silently take half of its new connections. A port
  // in use is an error ("cannot listen") instead.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  return builder.BuildAndStart();
}

}  // namespace

std::string ListenAddress(const std::string& host, int port) {
  if (absl::StrContains(host, ':') && !absl::StartsWith(host, "[")) {
    return absl::StrCat("[", host, "]:", port);
  }
  return absl::StrCat(host, ":", port);
}

Server::Server(ServerOptions options) : options_(std::move(options)) {}

Server::~Server() { Shutdown(); }

absl::Status Server::Listen() {
  if (grpc_server_) return absl::FailedPreconditionError("already listening");
  // Debian's Abseil is built without NDEBUG, so absl::Mutex (also gRPC's
  // mutex) keeps a process-wide lock-order graph behind one global lock on
  // every Lock() and ~Mutex: measured 5% of the server's CPU on empty RPCs.
  // TSan builds find lock-order problems instead.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  if (absl::Status s = CheckOptions(options_); !s.ok()) return s;
  auto creds = MakeCredentials(options_);
  if (!creds.ok()) return creds.status();
  if (!options_.map_store.empty()) {
    auto store = MapStore::Open(options_.map_store);
    if (!store.ok()) return store.status();
    store_ = *std::move(store);
  }
  if (!options_.record_path.empty()) {
    auto recorder = RequestRecorder::Open(options_.record_path);
    if (!recorder.ok()) return recorder.status();
    recorder_ = *std::move(recorder);
  }
  MapWatchHub::Options watch_options;
  watch_options.poll_interval = options_.watch_poll_interval;
  watch_ = std::make_unique<MapWatchHub>(watch_options);
  MapRegistry::Options registry_options;
  registry_options.cache_bytes = options_.cache_bytes;
  registry_options.store = store_.get();
  registry_options.on_event = [hub = watch_.get()](const MapEvent& e) { hub->Publish(e); };
  registry_ = std::make_unique<MapRegistry>(std::move(registry_options));
  const int workers = options_.workers > 0
                          ? options_.workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  plan_pool_ = std::make_unique<WorkerPool>("plan", workers, options_.queue);
  admin_pool_ = std::make_unique<WorkerPool>("admin", std::max(1, options_.admin_workers),
                                             options_.admin_queue);

  PlannerService::Deps deps = DepsFromOptions(options_);
  deps.registry = registry_.get();
  deps.plan_pool = plan_pool_.get();
  deps.admin_pool = admin_pool_.get();
  deps.metrics = &metrics_;
  deps.recorder = recorder_.get();
  deps.watch = watch_.get();
  service_ = std::make_unique<PlannerService>(std::move(deps));

  // gRPC's plugin serves reflection v1alpha; v1 is ours (see reflection_v1.h).
  reflection_v1_ = std::make_unique<ReflectionV1Service>(
      std::vector<std::string>{v1::PathPlanner::service_full_name(), "grpc.health.v1.Health",
                               grpc::reflection::v1::ServerReflection::service_full_name(),
                               "grpc.reflection.v1alpha.ServerReflection"});
  const std::string address = ListenAddress(options_.listen, options_.port);
  grpc_server_ =
      BuildGrpcServer(options_, address, *creds, {service_.get(), reflection_v1_.get()}, &port_);
  if (!grpc_server_ || port_ == 0) {
    grpc_server_.reset();
    return absl::UnavailableError(
        absl::StrCat("cannot listen on ", address, " (address in use or not local?)"));
  }
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  service_->set_server_id(absl::StrCat(host, ":", port_, "/", ::getpid()));
  SetServing(false);
  AddCollectors();
  if (options_.metrics_port >= 0) {
    metrics_http_ = std::make_unique<MetricsHttpServer>(&metrics_);
    if (absl::Status s = metrics_http_->Start(options_.listen, options_.metrics_port); !s.ok()) {
      Shutdown();
      return s;
    }
    spdlog::info("metrics on http://{}/metrics",
                 ListenAddress(options_.listen, metrics_http_->port()));
  }
  spdlog::info("listening on {}{} ({} workers, queue {}, cache {} MiB, store {})",
               ListenAddress(options_.listen, port_),
               options_.tls_cert.empty()
                   ? ""
                   : (options_.tls_client_ca.empty() ? " (TLS)" : " (mutual TLS)"),
               workers, options_.queue, options_.cache_bytes >> 20,
               store_ ? store_->dir() : std::string("none, memory only"));
  return absl::OkStatus();
}

absl::Status Server::LoadStore() {
  if (!grpc_server_) return absl::FailedPreconditionError("Listen() first");
  if (store_) {
    const absl::Time t0 = absl::Now();
    const MapRegistry::LoadReport report = registry_->LoadStore();
    spdlog::info("map store {}: {} maps loaded, {} unreadable files skipped ({:.1f} ms)",
                 store_->dir(), report.loaded, report.skipped,
                 absl::ToDoubleMilliseconds(absl::Now() - t0));
  }
  {
    absl::MutexLock lock(&mu_);
    if (shutting_down_) return absl::UnavailableError("shutting down");
  }
  watch_->StartPolling(registry_.get());
  SetServing(true);
  return absl::OkStatus();
}

absl::Status Server::Start() {
  if (absl::Status s = Listen(); !s.ok()) return s;
  return LoadStore();
}

void Server::SetServing(bool serving) {
  service_->SetState(serving ? PlannerService::State::kServing
                             : (service_->state() == PlannerService::State::kStarting
                                    ? PlannerService::State::kStarting
                                    : PlannerService::State::kDraining));
  if (grpc::HealthCheckServiceInterface* health = grpc_server_->GetHealthCheckService()) {
    // The service by name (health checks that name it) and "" with it.
    health->SetServingStatus(v1::PathPlanner::service_full_name(), serving);
    health->SetServingStatus(serving);
  }
}

void Server::BeginShutdown() {
  if (!grpc_server_) return;
  service_->SetState(PlannerService::State::kDraining);
  if (grpc::HealthCheckServiceInterface* health = grpc_server_->GetHealthCheckService()) {
    health->SetServingStatus(v1::PathPlanner::service_full_name(), false);
    health->SetServingStatus(false);
  }
}

void Server::Shutdown() {
  {
    absl::MutexLock lock(&mu_);
    if (shutting_down_) {
      mu_.Await(absl::Condition(&shut_down_));
      return;
    }
    shutting_down_ = true;
  }
  if (grpc_server_) {
    spdlog::info("shutting down: draining calls for up to {}",
                 absl::FormatDuration(options_.shutdown_grace));
    BeginShutdown();
    // Drain ourselves: gRPC's Shutdown(deadline) also waits for idle client
    // connections to go away (seconds), so it is called once our calls are
    // done (or the grace is over), with an immediate deadline that cancels
    // what is left and disconnects the rest.
    const absl::Time t0 = absl::Now();
    const absl::Time deadline = t0 + options_.shutdown_grace;
    while (service_->calls_in_flight() > 0 && absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(2));
    }
    if (service_->calls_in_flight() > 0) {
      spdlog::warn("shutdown grace over: cancelling {} calls", service_->calls_in_flight());
      registry_->Stop();  // Preparations in progress stop too.
    }
    grpc_server_->Shutdown(absl::ToChronoTime(absl::Now()));
    if (watch_) watch_->StopPolling();
    const absl::Time t1 = absl::Now();
    plan_pool_->Shutdown();
    admin_pool_->Shutdown();
    const absl::Time t2 = absl::Now();
    if (metrics_http_) metrics_http_->Stop();
    spdlog::info("shut down (calls drained in {:.1f} ms, pools {:.1f} ms, metrics {:.1f} ms)",
                 absl::ToDoubleMilliseconds(t1 - t0), absl::ToDoubleMilliseconds(t2 - t1),
                 absl::ToDoubleMilliseconds(absl::Now() - t2));
  }
  absl::MutexLock lock(&mu_);
  shut_down_ = true;
}

void Server::Wait() {
  absl::MutexLock lock(&mu_);
  mu_.Await(absl::Condition(&shut_down_));
}

int Server::metrics_port() const { return metrics_http_ ? metrics_http_->port() : -1; }

std::string Server::address() const { return ListenAddress(options_.listen, port_); }

void Server::AddCollectors() {
  metrics_.AddCollector([this](std::string* out) {
    const WorkerPool::Stats plan = plan_pool_->GetStats();
    const WorkerPool::Stats admin = admin_pool_->GetStats();
    AppendGauge(out, "dpnav_queue_depth", "Planning jobs waiting for a worker.", plan.queued);
    AppendGauge(out, "dpnav_queue_capacity", "Planning queue capacity (--queue).", plan.capacity);
    AppendGauge(out, "dpnav_workers", "Planning worker threads (--workers).", plan.workers);
    AppendGauge(out, "dpnav_workers_busy", "Planning workers running a job.", plan.busy);
    AppendCounter(out, "dpnav_queue_rejected_total",
                  "Planning calls refused with RESOURCE_EXHAUSTED: queue full.", plan.rejected);
    AppendCounter(out, "dpnav_queue_expired_total",
                  "Planning calls whose deadline passed in the queue (not run).", plan.expired);
    AppendGauge(out, "dpnav_admin_queue_depth", "Admin jobs waiting for a worker.", admin.queued);
    const RegistryStats r = registry_->Stats();
    AppendGauge(out, "dpnav_registered_maps", "Maps this server holds.", r.registered_maps);
    AppendGauge(out, "dpnav_prepared_maps", "Prepared maps in the cache (map x radius).",
                r.prepared_maps);
    AppendGauge(out, "dpnav_cache_bytes", "Bytes held by prepared maps.", r.cache_bytes);
    AppendGauge(out, "dpnav_cache_limit_bytes", "Cache bound (--cache-bytes).",
                r.cache_limit_bytes);
    AppendCounter(out, "dpnav_cache_hits_total", "Prepared-map lookups that hit the cache.",
                  r.hits);
    AppendCounter(out, "dpnav_cache_misses_total",
                  "Prepared-map lookups that started a preparation.", r.misses);
    AppendCounter(out, "dpnav_cache_evictions_total", "Prepared maps evicted (LRU).", r.evictions);
    AppendCounter(out, "dpnav_map_preparations_total", "Successful map preparations.",
                  r.preparations);
    AppendCounter(out, "dpnav_map_preparation_failures_total", "Failed map preparations.",
                  r.preparation_failures);
    AppendCounter(out, "dpnav_map_updates_total", "Versions made by UpdateMap on this server.",
                  r.updates);
    AppendCounter(out, "dpnav_map_update_seconds_total",
                  "Wall time of UpdateMap's edits and preparations.", r.update_seconds);
    AppendGauge(out, "dpnav_map_versions", "Live map versions this server holds.", r.versions_held);
    AppendCounter(out, "dpnav_map_expirations_total", "Versions expired by this server.",
                  r.expirations);
    AppendGauge(out, "dpnav_watch_streams", "WatchMap streams open.", watch_->watchers());
    // One counter, one sample per part: their sum is the preparations' total.
    absl::StrAppend(out,
                    "# HELP dpnav_map_preparation_seconds_total Wall time of successful map "
                    "preparations by part (their sum is the total).\n"
                    "# TYPE dpnav_map_preparation_seconds_total counter\n");
    for (const auto& [part, seconds] :
         {std::pair<const char*, double>{"inflate", r.inflate_seconds},
          {"raster", r.raster_seconds},
          {"skeleton", r.skeleton_seconds},
          {"corner_graph", r.corner_graph_seconds}}) {
      absl::StrAppend(out, "dpnav_map_preparation_seconds_total{part=\"", part, "\"} ", seconds,
                      "\n");
    }
    AppendCounter(out, "dpnav_store_loads_total", "Maps read from the map store.", r.store_loads);
    AppendGauge(out, "dpnav_serving", "1 when serving, 0 while starting or shutting down.",
                service_->state() == PlannerService::State::kServing ? 1 : 0);
    AppendCounter(out, "dpnav_recorded_requests_total", "Requests written by --record.",
                  recorder_ ? recorder_->records() : 0);
  });
}

}  // namespace dpnav::server
