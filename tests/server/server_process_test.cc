// dpnav-server as a real process (the build's server/dpnav-server) on
// loopback: --help, configuration from the environment, bad flags, SIGTERM
// drains and exits 0, and kill -9 loses no map whose registration was
// answered OK.
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include "absl/strings/match.h"
#include "absl/synchronization/notification.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

bool ExitedWith(int status, int code) { return WIFEXITED(status) && WEXITSTATUS(status) == code; }

std::string Addr(int port) { return absl::StrCat("127.0.0.1:", port); }

TEST(DpnavServerProcess, HelpListsEveryFlagWithItsEnvironmentVariable) {
  ServerProcess p({"--help"});
  const int status = p.Wait();
  EXPECT_TRUE(ExitedWith(status, 0)) << status;
  const std::string help = p.Log();
  for (const char* flag :
       {"port", "listen", "map-store", "cache-bytes", "workers", "queue", "shutdown-grace",
        "metrics-port", "record", "max-batch", "max-message-bytes", "max-map-cells", "auth-token",
        "tls-cert", "tls-key", "tls-client-ca", "log-level", "port-file", "lame-duck"}) {
    EXPECT_TRUE(absl::StrContains(help, absl::StrCat("--", flag, " "))) << flag << "\n" << help;
  }
  EXPECT_TRUE(absl::StrContains(help, "DPNAV_MAP_STORE"));
  EXPECT_TRUE(absl::StrContains(help, "DPNAV_PORT,"));
}

TEST(DpnavServerProcess, TakesItsConfigurationFromTheEnvironment) {
  const std::string store = TempDir("env_store");
  const int metrics = FreePort();
  ServerProcess p({"--auth-token=from-the-command-line"},
                  {"DPNAV_PORT=0", "DPNAV_MAP_STORE=" + store, "DPNAV_AUTH_TOKEN=from-the-env",
                   absl::StrCat("DPNAV_METRICS_PORT=", metrics), "DPNAV_LOG_LEVEL=debug"});
  const int port = p.WaitForPort();
  ASSERT_GT(port, 0) << p.Log();
  auto stub = Stub(Addr(port));
  v1::RegisterMapResponse resp;
  // The command line wins over the environment.
  EXPECT_EQ(Register(*stub, RectWorldMap(), &resp, 0, "from-the-env").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  ASSERT_TRUE(Register(*stub, RectWorldMap(), &resp, 0, "from-the-command-line").ok());
  EXPECT_TRUE(std::filesystem::exists(store + "/" + resp.map_id() + ".dpmap"));
  EXPECT_TRUE(absl::StrContains(HttpGet(metrics, "/metrics"), "dpnav_registered_maps 1\n"));
  p.Signal(SIGTERM);
  EXPECT_TRUE(ExitedWith(p.Wait(), 0));
  const std::string log = p.Log();
  EXPECT_TRUE(absl::StrContains(log, absl::StrCat("listening on 127.0.0.1:", port))) << log;
  EXPECT_TRUE(absl::StrContains(log, "RegisterMap UNAUTHENTICATED")) << log;  // Debug lines.
  EXPECT_TRUE(absl::StrContains(log, "map " + resp.map_id() + " 'wall' registered")) << log;
}

TEST(DpnavServerProcess, RefusesBadConfiguration) {
  const std::vector<std::vector<std::string>> bad = {
      {"--port=not-a-number"},
      {"--cache-bytes=lots"},
      {"--tls-cert=/nonexistent/cert.pem", "--tls-key=/nonexistent/key.pem"},
      {"--tls-client-ca=/tmp/ca.pem"},
      {"--log-level=loud"},
      {"--listen=203.0.113.7"},  // Not an address of this machine.
      {"unexpected-positional"},
  };
  for (const auto& args : bad) {
    ServerProcess p(args);
    const int status = p.Wait();
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << args[0] << ": " << status << "\n"
                                                               << p.Log();
  }
  // An environment variable with a bad value is refused the same way.
  ServerProcess p({}, {"DPNAV_WORKERS=many"});
  EXPECT_TRUE(ExitedWith(p.Wait(), 2)) << p.Log();
  EXPECT_TRUE(absl::StrContains(p.Log(), "DPNAV_WORKERS")) << p.Log();
}

TEST(DpnavServerProcess, SigtermDrainsInFlightCallsAndExitsZero) {
  const int metrics = FreePort();
  ServerProcess p({"--port=0", "--workers=1", "--max-batch=100000", "--shutdown-grace=30s",
                   absl::StrCat("--metrics-port=", metrics)});
  const int port = p.WaitForPort();
  ASSERT_GT(port, 0) << p.Log();
  auto stub = Stub(Addr(port));
  v1::RegisterMapRequest reg;
  *reg.mutable_map() = RandomRectWorld(120, 2026, "slow");
  reg.mutable_options()->set_raster_resolution(40);
  v1::RegisterMapResponse registered;
  auto rc = Ctx(absl::Seconds(60));
  ASSERT_TRUE(stub->RegisterMap(rc.get(), reg, &registered).ok());
  // Size a batch to keep the worker busy for about half a second.
  v1::PlanPathsRequest batch;
  batch.set_map_id(registered.map_id());
  batch.mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(0, 13000), y(0, 10000);
  for (int k = 0; k < 32; ++k) {
    v1::PlanQuery* q = batch.add_queries();
    *q->mutable_start() = P(x(rng), y(rng));
    *q->mutable_goal() = P(x(rng), y(rng));
  }
  double per_query_us = 1;
  for (int round = 0; round < 2; ++round) {
    v1::PlanPathsResponse r;
    auto c = Ctx(absl::Seconds(60));
    ASSERT_TRUE(stub->PlanPaths(c.get(), batch, &r).ok());
    double total = 0;
    for (const auto& item : r.results()) total += item.plan_us();
    per_query_us = std::max(1.0, total / 32);
  }
  const int n = static_cast<int>(std::clamp(5e5 / per_query_us, 32.0, 50000.0));
  while (batch.queries_size() < n) *batch.add_queries() = batch.queries(batch.queries_size() % 32);

  auto ctx = Ctx(absl::Seconds(60));
  v1::PlanPathsResponse response;
  grpc::Status status;
  absl::Notification done;
  stub->async()->PlanPaths(ctx.get(), &batch, &response, [&](grpc::Status s) {
    status = std::move(s);
    done.Notify();
  });
  ASSERT_TRUE(WaitFor(
      [&] { return absl::StrContains(HttpGet(metrics, "/metrics"), "dpnav_workers_busy 1\n"); }));
  p.Signal(SIGTERM);
  ASSERT_TRUE(done.WaitForNotificationWithTimeout(absl::Seconds(60)));
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.results_size(), n);
  EXPECT_TRUE(ExitedWith(p.Wait(), 0)) << p.Log();
  EXPECT_TRUE(absl::StrContains(p.Log(), "received SIGTERM")) << p.Log();
}

TEST(DpnavServerProcess, KillNineLosesNoAcknowledgedMap) {
  const std::string dir = TempDir("kill9");
  const std::string store = dir + "/store";
  std::vector<std::string> acknowledged;
  for (int round = 0; round < 3; ++round) {
    ServerProcess p({"--port=0", "--map-store=" + store}, {}, dir);
    const int port = p.WaitForPort();
    ASSERT_GT(port, 0) << p.Log();
    auto stub = Stub(Addr(port));
    // Everything acknowledged before (in earlier rounds) is here.
    v1::ListMapsResponse list;
    auto lc = Ctx();
    ASSERT_TRUE(stub->ListMaps(lc.get(), {}, &list).ok());
    std::set<std::string> present;
    for (const auto& m : list.maps()) present.insert(m.map_id());
    for (const std::string& id : acknowledged) EXPECT_TRUE(present.count(id)) << id;
    // Stream registrations of distinct maps; kill -9 in the middle.
    std::mutex mu;
    std::atomic<bool> stop{false};
    std::thread client([&] {
      for (int k = 0; !stop.load(); ++k) {
        v1::RegisterMapResponse resp;
        v1::Map m = RandomRectWorld(5, static_cast<uint32_t>(round * 1000 + k), "stream");
        if (Register(*stub, m, &resp).ok()) {
          std::lock_guard<std::mutex> lock(mu);
          acknowledged.push_back(resp.map_id());
        }
      }
    });
    const size_t before = acknowledged.size();
    ASSERT_TRUE(WaitFor([&] {
      std::lock_guard<std::mutex> lock(mu);
      return acknowledged.size() >= before + 3;
    }));
    p.Signal(SIGKILL);
    const int status = p.Wait();
    stop.store(true);
    client.join();
    EXPECT_TRUE(WIFSIGNALED(status)) << status << "\n" << p.Log();
  }
  ServerProcess p({"--port=0", "--map-store=" + store}, {}, dir);
  const int port = p.WaitForPort();
  ASSERT_GT(port, 0) << p.Log();
  auto stub = Stub(Addr(port));
  for (const std::string& id : acknowledged) {
    v1::GetMapRequest get;
    get.set_map_id(id);
    v1::GetMapResponse info;
    auto ctx = Ctx();
    EXPECT_TRUE(stub->GetMap(ctx.get(), get, &info).ok()) << id;
  }
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  ASSERT_TRUE(
      stub->PlanPath(ctx.get(), PlanRequest(acknowledged[0], P(1, 1), P(12999, 9999)), &plan).ok());
  EXPECT_NE(plan.outcome(), v1::OUTCOME_UNSPECIFIED);
  EXPECT_FALSE(absl::StrContains(p.Log(), "skipping")) << p.Log();
}

}  // namespace
}  // namespace dpnav::server
