// The server's security and overload requirements on a real dpnav-server process:
//  - by default it listens on loopback only: the kernel's socket table
//    (/proc/net/tcp, tcp6) shows the gRPC and metrics ports bound to
//    127.0.0.1 and nothing else, and a non-loopback address of this machine
//    (when there is one) refuses the connection;
//  - far above its capacity (one worker, a queue of 4, an open loop of
//    dpnav-loadtest at 4000 requests/s for 2 s, at most 512 in flight) it
//    stays up, its memory stays bounded (VmRSS sampled every 20 ms), every
//    call ends OK or RESOURCE_EXHAUSTED (nothing else; the load tester's
//    per-status latency counts add up), and afterwards it is SERVING and
//    plans. No latency is asserted (that is for the benchmark).
// The overload figures at twice the measured capacity are in
// bench/README.md ("Overload at 2x capacity"); this test only asserts the
// behaviour, with bounds far from the measured values.
#include <ifaddrs.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <set>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "testing/test_support.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

std::string Addr(int port) { return absl::StrCat("127.0.0.1:", port); }

// Local addresses (hex, as the kernel prints them) of the listening TCP
// sockets on `port`, from /proc/net/tcp and /proc/net/tcp6.
std::set<std::string> ListeningAddresses(int port) {
  std::set<std::string> out;
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // Header.
    while (std::getline(in, line)) {
      std::vector<std::string> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
      if (f.size() < 4 || f[3] != "0A") continue;  // 0A: LISTEN.
      std::vector<std::string> local = absl::StrSplit(f[1], ':');
      int p = 0;
      if (local.size() != 2 || !absl::SimpleHexAtoi(local[1], &p) || p != port) continue;
      out.insert(local[0]);
    }
  }
  return out;
}

// True for the kernel's hex of a loopback address: 127.x.x.x (IPv4, or
// mapped into IPv6 as ::ffff:127.x.x.x, which gRPC binds for "127.0.0.1") or
// ::1.
bool IsLoopbackHex(const std::string& hex) {
  if (hex.size() == 8) return hex.substr(6) == "7F";
  if (hex.size() != 32) return false;
  if (hex == "00000000000000000000000001000000") return true;  // ::1
  return hex.substr(0, 24) == "0000000000000000FFFF0000" && hex.substr(30) == "7F";
}

// A non-loopback IPv4 address of this machine, or "" when there is none.
std::string NonLoopbackAddress() {
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return "";
  std::string found;
  for (ifaddrs* a = list; a != nullptr && found.empty(); a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if ((ntohl(in->sin_addr.s_addr) >> 24) == 127) continue;
    char buf[INET_ADDRSTRLEN];
    if (::inet_ntop(AF_INET, &in->sin_addr, buf, sizeof buf) != nullptr) found = buf;
  }
  ::freeifaddrs(list);
  return found;
}

// True when a TCP connection to ip:port is accepted (5 s timeout).
bool Connects(const std::string& ip, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, ip.c_str(), &addr.sin_addr);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

TEST(ServerListen, LoopbackOnlyByDefault) {
  EXPECT_EQ(ServerOptions().listen, "127.0.0.1");
  const int metrics = FreePort();
  ServerProcess p({"--port=0", absl::StrCat("--metrics-port=", metrics)});
  const int port = p.WaitForPort();
  ASSERT_GT(port, 0) << p.Log();
  // A wildcard bind would show 00000000 (or the all-zero IPv6 address).
  for (const int p : {port, metrics}) {
    const std::set<std::string> addresses = ListeningAddresses(p);
    EXPECT_FALSE(addresses.empty()) << p;
    for (const std::string& hex : addresses) EXPECT_TRUE(IsLoopbackHex(hex)) << p << ": " << hex;
  }
  EXPECT_EQ(Health(Addr(port)), grpc::health::v1::HealthCheckResponse::SERVING);
  const std::string other = NonLoopbackAddress();
  if (!other.empty()) {
    EXPECT_FALSE(Connects(other, port)) << other << ":" << port << " accepted a connection";
    EXPECT_FALSE(Connects(other, metrics)) << other << ":" << metrics;
  }
  EXPECT_TRUE(Connects("127.0.0.1", port));
  p.Signal(SIGTERM);
  EXPECT_EQ(p.Wait(), 0) << p.Log();
}

// VmRSS / VmHWM of `pid` in KiB (0 when unreadable).
int64_t StatusKib(pid_t pid, const std::string& key) {
  std::ifstream in(absl::StrCat("/proc/", pid, "/status"));
  std::string line;
  while (std::getline(in, line)) {
    if (!absl::StartsWith(line, key + ":")) continue;
    std::vector<std::string> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
    int64_t v = 0;
    if (f.size() >= 2 && absl::SimpleAtoi(f[1], &v)) return v;
  }
  return 0;
}

// Runs a project binary to completion (bounded), stdout and stderr to files.
int RunTool(const std::vector<std::string>& args, const std::string& log,
            absl::Duration timeout = absl::Seconds(60)) {
  std::vector<std::string> argv = args;
  std::vector<char*> cargv;
  for (std::string& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(cargv[0], cargv.data());
    ::_exit(127);
  }
  ::close(fd);
  int status = 0;
  if (!WaitFor([&] { return ::waitpid(pid, &status, WNOHANG) == pid; }, timeout)) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(ServerOverload, FarAboveCapacityStaysUpWithBoundedMemory) {
  const std::string loadtest = ::dpnav::testing::BinaryPath("client/loadtest/dpnav-loadtest");
  ASSERT_TRUE(fs::exists(loadtest)) << "build dpnav-loadtest first";
  const std::string dir = TempDir("overload");
  const std::string replay = dir + "/warehouse.replay";
  ASSERT_EQ(RunTool({loadtest, "synth", "--map",
                     ::dpnav::testing::SourcePath("examples/maps/warehouse.json"), "--requests",
                     "500", "--seed", "6", "--out", replay},
                    dir + "/synth.log"),
            0)
      << ReadFile(dir + "/synth.log");

  ServerProcess p({"--port=0", "--workers=1", "--queue=4"}, {}, dir);
  const int port = p.WaitForPort();
  ASSERT_GT(port, 0) << p.Log();
  const int64_t rss_before = StatusKib(p.pid(), "VmRSS");

  std::atomic<bool> done{false};
  std::atomic<int64_t> rss_max{0};
  std::thread sampler([&] {
    while (!done.load()) {
      rss_max.store(std::max(rss_max.load(), StatusKib(p.pid(), "VmRSS")));
      absl::SleepFor(absl::Milliseconds(20));
    }
  });
  const std::string json = dir + "/report.json";
  const int rc = RunTool(
      {loadtest, "run", "--target", Addr(port), "--replay", replay, "--rate", "4000", "--duration",
       "2", "--max-in-flight", "512", "--no-retry", "--quiet", "--json", json},
      dir + "/run.log", absl::Seconds(90));
  done.store(true);
  sampler.join();
  ASSERT_EQ(rc, 0) << ReadFile(dir + "/run.log");
  const nlohmann::json report = nlohmann::json::parse(ReadFile(json));
  const int64_t rss_after = StatusKib(p.pid(), "VmRSS");
  const int64_t hwm = StatusKib(p.pid(), "VmHWM");
  std::printf(
      "overload: %s\nVmRSS before %lld KiB, max during %lld KiB, after %lld KiB, "
      "VmHWM %lld KiB\n",
      report["status"].dump().c_str(), static_cast<long long>(rss_before),
      static_cast<long long>(rss_max.load()), static_cast<long long>(rss_after),
      static_cast<long long>(hwm));

  // The server is still there, bounded, and every call got OK or a quick
  // RESOURCE_EXHAUSTED.
  ASSERT_EQ(::waitpid(p.pid(), nullptr, WNOHANG), 0) << "the server died\n" << p.Log();
  EXPECT_GT(rss_before, 0);
  EXPECT_LT(hwm, 384 * 1024) << "memory under overload";
  const int64_t completed = report["completed"].get<int64_t>();
  EXPECT_EQ(completed, report["requests"].get<int64_t>());
  const int64_t ok = report["status"].value("OK", int64_t{0});
  const int64_t rejected = report["status"].value("RESOURCE_EXHAUSTED", int64_t{0});
  EXPECT_GT(ok, 0);
  EXPECT_GT(rejected, 0) << "4000 req/s on one worker must overflow a queue of 4";
  EXPECT_EQ(ok + rejected, completed) << report["status"].dump();
  const auto& by_status = report["latency_by_status_us"];
  ASSERT_TRUE(by_status.contains("RESOURCE_EXHAUSTED")) << by_status.dump();
  EXPECT_EQ(by_status["RESOURCE_EXHAUSTED"]["count"].get<int64_t>(), rejected);
  EXPECT_EQ(by_status["OK"]["count"].get<int64_t>(), ok);
  // The report keeps the server's own words for the rejection.
  EXPECT_TRUE(
      absl::StrContains(report["first_error"].value("RESOURCE_EXHAUSTED", ""), "queue is full"))
      << report["first_error"].dump();

  EXPECT_EQ(Health(Addr(port)), grpc::health::v1::HealthCheckResponse::SERVING);
  auto stub = Stub(Addr(port));
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  ASSERT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 50), P(90, 50)), &plan).ok());
  EXPECT_EQ(plan.outcome(), v1::OUTCOME_OK);
  p.Signal(SIGTERM);
  EXPECT_EQ(p.Wait(), 0) << p.Log();
}

}  // namespace
}  // namespace dpnav::server
