#include "server/metrics_http.h"

#include <civetweb.h>

#include <mutex>

#include "absl/strings/str_cat.h"

namespace dpnav::server {

MetricsHttpServer::~MetricsHttpServer() { Stop(); }

int MetricsHttpServer::Handle(::mg_connection* conn, void* self) {
  const auto* server = static_cast<MetricsHttpServer*>(self);
  const mg_request_info* info = mg_get_request_info(conn);
  if (info == nullptr ||
      (std::string(info->request_method) != "GET" && std::string(info->request_method) != "HEAD")) {
    mg_send_http_error(conn, 405, "%s", "only GET is supported\n");
    return 405;
  }
  const std::string body = server->metrics_->Render();
  mg_send_http_ok(conn, "text/plain; version=0.0.4; charset=utf-8",
                  static_cast<long long>(body.size()));
  if (std::string(info->request_method) == "GET") mg_write(conn, body.data(), body.size());
  return 200;
}

absl::Status MetricsHttpServer::Start(const std::string& host, int port) {
  static std::once_flag init;
  std::call_once(init, [] { mg_init_library(0); });
  std::string h = host;
  if (h == "::" || h == "[::]") h = "0.0.0.0";
  if (h == "::1" || h == "[::1]" || h == "localhost") h = "127.0.0.1";
  const std::string ports = absl::StrCat(h, ":", port);
  const char* options[] = {"listening_ports",    ports.c_str(), "num_threads", "2",
                           "request_timeout_ms", "10000",       nullptr};
  mg_callbacks callbacks{};
  ctx_ = mg_start(&callbacks, nullptr, options);
  if (ctx_ == nullptr) {
    return absl::UnavailableError(absl::StrCat("metrics: cannot listen on ", ports));
  }
  mg_set_request_handler(ctx_, "/metrics", &MetricsHttpServer::Handle, this);
  mg_server_port bound[4];
  const int n = mg_get_server_ports(ctx_, 4, bound);
  port_ = n > 0 ? bound[0].port : port;
  return absl::OkStatus();
}

void MetricsHttpServer::Stop() {
  if (ctx_ != nullptr) {
    mg_stop(ctx_);
    ctx_ = nullptr;
  }
}

}  // namespace dpnav::server
