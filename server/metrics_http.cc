#include "server/metrics_http.h"

#include <arpa/inet.h>
#include <civetweb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <thread>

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
  host_ = h == "0.0.0.0" ? "127.0.0.1" : h;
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
  if (ctx_ == nullptr) return;
  // civetweb's listener polls in 2 s quanta; a connection wakes it so that
  // mg_stop() returns at once instead of up to 2 s later.
  std::atomic<bool> stopped{false};
  std::thread stopper([&] {
    mg_stop(ctx_);
    stopped.store(true);
  });
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port_));
  const bool wakeable = ::inet_pton(AF_INET, host_.c_str(), &addr.sin_addr) == 1;
  for (int k = 0; wakeable && k < 100 && !stopped.load(); ++k) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd >= 0) {
      ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
      ::close(fd);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stopper.join();
  ctx_ = nullptr;
}

}  // namespace dpnav::server
