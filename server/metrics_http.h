// Serves Metrics::Render() at GET /metrics over HTTP with civetweb (the
// `--metrics-port` endpoint Prometheus scrapes). Debian's civetweb has no
// IPv6, so IPv6 listen addresses map to their IPv4 counterparts.
//
// Thread-safe: civetweb answers on its own threads; Start/Stop are called by
// the owner only.
#ifndef DPNAV_SERVER_METRICS_HTTP_H_
#define DPNAV_SERVER_METRICS_HTTP_H_

#include <string>

#include "absl/status/status.h"
#include "server/metrics.h"

struct mg_context;
struct mg_connection;

namespace dpnav::server {

class MetricsHttpServer {
 public:
  explicit MetricsHttpServer(const Metrics* metrics) : metrics_(metrics) {}
  ~MetricsHttpServer();
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  // Listens on host:port (port 0 picks a free one).
  absl::Status Start(const std::string& host, int port);
  void Stop();
  int port() const { return port_; }

 private:
  static int Handle(::mg_connection* conn, void* self);

  const Metrics* metrics_;
  ::mg_context* ctx_ = nullptr;
  int port_ = 0;
  std::string host_;  // An address of the listener to connect to (IPv4).
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_METRICS_HTTP_H_
