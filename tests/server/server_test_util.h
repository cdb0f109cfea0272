// Helpers for the server tests: tiny maps in every format, an in-process
// server on a free loopback port, stubs, health checks, a bounded HTTP GET,
// and a real dpnav-server process for the process-level tests.
#ifndef DPNAV_TESTS_SERVER_SERVER_TEST_UTIL_H_
#define DPNAV_TESTS_SERVER_SERVER_TEST_UTIL_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "server/server.h"
#include "testing/test_support.h"

namespace dpnav::server::testing {

namespace fs = std::filesystem;

// A fresh empty directory under the test's temporary directory.
inline std::string TempDir(const std::string& name) {
  const char* base = std::getenv("TEST_TMPDIR");
  fs::path root = base ? fs::path(base) : fs::temp_directory_path();
  fs::path dir = root / absl::StrCat("dpnav_server_", ::getpid(), "_", name, "_",
                                     std::chrono::steady_clock::now().time_since_epoch().count());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// A 100 x 100 world with one 20 x 60 wall in the middle (x 40..60, y 20..80).
inline v1::Map RectWorldMap(const std::string& name = "wall") {
  v1::Map m;
  m.set_name(name);
  v1::RectWorld* w = m.mutable_rect_world();
  w->set_width(100);
  w->set_height(100);
  v1::Rectangle* r = w->add_obstacles();
  r->set_min_x(40);
  r->set_min_y(20);
  r->set_max_x(60);
  r->set_max_y(80);
  return m;
}

// `count` random boxes on a 13000 x 10000 plane (the paper's setting), fixed
// seed: a world on which planning takes measurable time.
inline v1::Map RandomRectWorld(int count, uint32_t seed, const std::string& name = "random") {
  v1::Map m;
  m.set_name(name);
  v1::RectWorld* w = m.mutable_rect_world();
  w->set_width(13000);
  w->set_height(10000);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0, 12500), y(0, 9500), s(100, 500);
  for (int k = 0; k < count; ++k) {
    v1::Rectangle* r = w->add_obstacles();
    r->set_min_x(x(rng));
    r->set_min_y(y(rng));
    r->set_max_x(r->min_x() + s(rng));
    r->set_max_y(r->min_y() + s(rng));
  }
  return m;
}

// The 8 x 6 grid used in several formats: a wall at column 4, rows 0..3
// (row 0 = first text row in MovingAI, lowest y in a raw grid).
inline constexpr int kGridW = 8;
inline constexpr int kGridH = 6;
inline bool GridBlocked(int i, int j) { return i == 4 && j <= 3; }

inline v1::Map GridMap(const std::string& name = "grid") {
  v1::Map m;
  m.set_name(name);
  v1::OccupancyGrid* g = m.mutable_grid();
  g->set_width(kGridW);
  g->set_height(kGridH);
  g->set_resolution(1.0);
  std::string cells;
  for (int j = 0; j < kGridH; ++j) {
    for (int i = 0; i < kGridW; ++i) cells.push_back(GridBlocked(i, j) ? 1 : 0);
  }
  g->set_cells(cells);
  return m;
}

inline std::string MovingAiText() {
  std::string t = absl::StrCat("type octile\nheight ", kGridH, "\nwidth ", kGridW, "\nmap\n");
  for (int j = 0; j < kGridH; ++j) {
    for (int i = 0; i < kGridW; ++i) t.push_back(GridBlocked(i, j) ? '@' : '.');
    t.push_back('\n');
  }
  return t;
}

inline v1::Map MovingAiMap(const std::string& name = "movingai") {
  v1::Map m;
  m.set_name(name);
  m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_MOVINGAI);
  m.mutable_encoded()->set_data(MovingAiText());
  return m;
}

// ROS map_server map of the same grid: image rows top (high y) first, so
// grid row j is image row H-1-j; 0 = occupied (black), 254 = free.
inline std::string RosPgm() {
  std::string p = absl::StrCat("P5\n", kGridW, " ", kGridH, "\n255\n");
  for (int row = 0; row < kGridH; ++row) {
    const int j = kGridH - 1 - row;
    for (int i = 0; i < kGridW; ++i) p.push_back(static_cast<char>(GridBlocked(i, j) ? 0 : 254));
  }
  return p;
}

inline std::string RosYaml() {
  return "image: tiny.pgm\nresolution: 0.5\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\n"
         "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
}

inline v1::Map RosMap(const std::string& name = "ros") {
  v1::Map m;
  m.set_name(name);
  m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_ROS_YAML);
  m.mutable_encoded()->set_data(RosYaml());
  m.mutable_encoded()->set_image(RosPgm());
  return m;
}

inline v1::Map RectWorldJsonMap() {
  v1::Map m;
  m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_RECT_WORLD_JSON);
  m.mutable_encoded()->set_data(
      R"({"name": "wall", "width": 100, "height": 100,
          "obstacles": [{"min_x": 40, "min_y": 20, "max_x": 60, "max_y": 80}]})");
  return m;
}

inline v1::Point P(double x, double y) {
  v1::Point p;
  p.set_x(x);
  p.set_y(y);
  return p;
}

inline ServerOptions TestOptions() {
  ServerOptions o;
  o.listen = "127.0.0.1";
  o.port = 0;
  o.workers = 2;
  o.queue = 16;
  o.shutdown_grace = absl::Seconds(5);
  return o;
}

inline std::unique_ptr<Server> StartServer(ServerOptions o) {
  auto server = std::make_unique<Server>(std::move(o));
  const absl::Status s = server->Start();
  EXPECT_TRUE(s.ok()) << s;
  return server;
}

inline std::shared_ptr<grpc::Channel> Channel(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

inline std::unique_ptr<v1::PathPlanner::Stub> Stub(const std::string& address) {
  return v1::PathPlanner::NewStub(Channel(address));
}

// A context with a deadline (every test call is bounded in time).
inline std::unique_ptr<grpc::ClientContext> Ctx(absl::Duration timeout = absl::Seconds(20)) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + absl::ToChronoSeconds(timeout) +
                    std::chrono::milliseconds(absl::ToInt64Milliseconds(timeout) % 1000));
  return ctx;
}

inline grpc::Status Register(v1::PathPlanner::Stub& stub, const v1::Map& map,
                             v1::RegisterMapResponse* response, double robot_radius = 0,
                             const std::string& token = "") {
  v1::RegisterMapRequest req;
  *req.mutable_map() = map;
  req.mutable_options()->set_robot_radius(robot_radius);
  auto ctx = Ctx(absl::Seconds(60));
  if (!token.empty()) ctx->AddMetadata("authorization", "Bearer " + token);
  return stub.RegisterMap(ctx.get(), req, response);
}

// Registers and returns the id (failing the test on error).
inline std::string MustRegister(v1::PathPlanner::Stub& stub, const v1::Map& map,
                                double robot_radius = 0) {
  v1::RegisterMapResponse resp;
  const grpc::Status s = Register(stub, map, &resp, robot_radius);
  EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  return resp.map_id();
}

inline v1::PlanPathRequest PlanRequest(const std::string& id, v1::Point start, v1::Point goal,
                                       v1::Planner planner = v1::PLANNER_VISIBILITY) {
  v1::PlanPathRequest r;
  r.set_map_id(id);
  *r.mutable_start() = start;
  *r.mutable_goal() = goal;
  r.mutable_options()->set_planner(planner);
  return r;
}

// grpc.health.v1 Check of `service` ("" = the whole server); UNKNOWN when
// the call fails.
inline grpc::health::v1::HealthCheckResponse::ServingStatus Health(
    const std::string& address, const std::string& service = "") {
  auto stub = grpc::health::v1::Health::NewStub(Channel(address));
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  auto ctx = Ctx(absl::Seconds(5));
  const grpc::Status s = stub->Check(ctx.get(), req, &resp);
  if (!s.ok()) return grpc::health::v1::HealthCheckResponse::UNKNOWN;
  return resp.status();
}

// Polls `condition` every 2 ms for up to `timeout`.
inline bool WaitFor(const std::function<bool()>& condition,
                    absl::Duration timeout = absl::Seconds(20)) {
  const absl::Time end = absl::Now() + timeout;
  while (absl::Now() < end) {
    if (condition()) return true;
    absl::SleepFor(absl::Milliseconds(2));
  }
  return condition();
}

// GET http://127.0.0.1:port/path; returns the whole response ("" on error).
inline std::string HttpGet(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    const std::string req = absl::StrCat("GET ", path, " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n");
    if (::write(fd, req.data(), req.size()) == static_cast<ssize_t>(req.size())) {
      char buf[4096];
      ssize_t n;
      while ((n = ::read(fd, buf, sizeof buf)) > 0) out.append(buf, n);
    }
  }
  ::close(fd);
  return out;
}

// A free TCP port on 127.0.0.1 (bound then released; fine for tests).
inline int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A real dpnav-server process (BinaryPath("server/dpnav-server")), its
// stderr in a log file, killed (SIGKILL) by the destructor if still running.
class ServerProcess {
 public:
  ServerProcess(std::vector<std::string> args, std::vector<std::string> env = {},
                const std::string& dir = TempDir("proc"))
      : port_file_(dir + "/port"), log_(dir + "/server.log") {
    fs::remove(port_file_);
    std::vector<std::string> argv = {::dpnav::testing::BinaryPath("server/dpnav-server")};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.push_back("--port-file=" + port_file_);
    // Everything allocated before fork(): only async-signal-safe calls in
    // the child (the test process has gRPC threads).
    // `env` first: getenv() finds the first of duplicate names.
    std::vector<std::string> envs = env;
    for (char** e = environ; *e != nullptr; ++e) envs.emplace_back(*e);
    std::vector<char*> cenv;
    for (std::string& e : envs) cenv.push_back(e.data());
    cenv.push_back(nullptr);
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::execve(cargv[0], cargv.data(), cenv.data());
      ::_exit(127);
    }
    ::close(fd);
  }
  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  // Waits for the port file; 0 when the process died or timed out.
  int WaitForPort(absl::Duration timeout = absl::Seconds(20)) {
    int port = 0;
    WaitFor(
        [&] {
          std::ifstream in(port_file_);
          if (in >> port && port > 0) return true;
          int status;
          if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            exited_ = true;
            exit_status_ = status;
            return true;
          }
          return false;
        },
        timeout);
    return exited_ ? 0 : port;
  }

  void Signal(int sig) { ::kill(pid_, sig); }

  // Waits for exit; the wait status, or -1 on timeout (then SIGKILLs).
  int Wait(absl::Duration timeout = absl::Seconds(20)) {
    if (exited_) return exit_status_;
    int status = 0;
    const bool done = WaitFor([&] { return ::waitpid(pid_, &status, WNOHANG) == pid_; }, timeout);
    if (!done) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      exited_ = true;
      return -1;
    }
    exited_ = true;
    exit_status_ = status;
    return status;
  }

  std::string Log() const { return ReadFile(log_); }
  pid_t pid() const { return pid_; }

 private:
  std::string port_file_;
  std::string log_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_status_ = 0;
};

}  // namespace dpnav::server::testing

#endif  // DPNAV_TESTS_SERVER_SERVER_TEST_UTIL_H_
