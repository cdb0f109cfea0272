// A restarted server loses no idempotent call: the cases replica_test.cc (RestartTest: kill -9,
// PlanPath + ValidatePath through the client library) leaves out:
//  - a graceful stop (SIGTERM: NOT_SERVING, new calls UNAVAILABLE, drain,
//    exit 0) and a restart on the same port and store, under a closed-loop
//    load of all three idempotent calls (PlanPath, GetMap, ValidatePath)
//    through the client library with wait_for_ready and its retry policy;
//  - dpnav-loadtest replaying a synthetic recording (open loop) through a
//    kill -9 and a restart, with --wait-for-ready and the default retries.
// Both assert that every request ends OK (zero failures) and print the counts.
// The restarted server meets the backlog of the gap at once (calls waiting
// for it plus retries): at 400 req/s and a ~0.3 s gap that is more than the
// default --queue of 64, and the excess is answered RESOURCE_EXHAUSTED (not
// retried: it means overload). So the open-loop case runs with --queue 1024,
// sized for the backlog; bench/README.md ("Overload at 2x capacity") has
// the figures with the default queue.
#include <atomic>
#include <cstdio>
#include <fstream>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "tests/client/client_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::LoadtestBinary;
using dpnav::testing::ReadScenarioQueries;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::ServerProcess;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;

const std::string kWarehouse = SourcePath("examples/maps/warehouse.json");

constexpr int kCalls = 3000;
constexpr int kInFlight = 24;

TEST(RestartReplayTest, SigtermAndRestartUnderPlanGetValidateLoadLosesNoCall) {
  TempDir store;
  auto server = ServerProcess::Start({"--map-store", store.path(), "--shutdown-grace", "5s"});
  ASSERT_NE(server, nullptr);
  const int port = server->port();
  auto client_or = Client::Create(dpnav::testing::RestartTolerantOptions(server->address()));
  ASSERT_TRUE(client_or.ok()) << client_or.status();
  Client& client = **client_or;
  const auto queries = ReadScenarioQueries(SourcePath("examples/maps/warehouse.scen"));
  ASSERT_GE(queries.size(), 3u);
  auto reg = client.RegisterMapFile(kWarehouse);
  ASSERT_TRUE(reg.ok()) << reg.status();
  const std::string id = reg->map_id();

  std::atomic<int> next{0}, done{0};
  // 0: before the stop, 1: SIGTERM sent, 2: the old process has exited.
  std::atomic<int> phase{0};
  int ok[3] = {0, 0, 0};  // PlanPath, GetMap, ValidatePath.
  int after_stop = 0, after_exit = 0;
  absl::Mutex mu;
  std::vector<std::string> errors;
  absl::Notification third, all_done;
  std::function<void()> issue;
  auto finish = [&](int kind, const absl::Status& s) {
    {
      absl::MutexLock lock(&mu);
      if (s.ok()) {
        ++ok[kind];
      } else {
        errors.push_back(s.ToString());
      }
      if (phase.load() >= 1) ++after_stop;
      if (phase.load() >= 2) ++after_exit;  // Sent or retried through the gap.
    }
    const int n = done.fetch_add(1) + 1;
    if (n == kCalls / 3) third.Notify();
    issue();
    if (n == kCalls) all_done.Notify();
  };
  issue = [&] {
    const int i = next.fetch_add(1);
    if (i >= kCalls) return;
    const ScenarioQuery& q = queries[static_cast<size_t>(i) % queries.size()];
    switch (i % 3) {
      case 0: {
        v1::PlanPathRequest r;
        r.set_map_id(id);
        r.mutable_start()->set_x(q.start.x());
        r.mutable_start()->set_y(q.start.y());
        r.mutable_goal()->set_x(q.goal.x());
        r.mutable_goal()->set_y(q.goal.y());
        client.PlanPathAsync(r, [&](absl::StatusOr<v1::PlanPathResponse> p) {
          absl::Status s = p.status();
          if (p.ok() && p->outcome() != v1::OUTCOME_OK) s = absl::InternalError(p->message());
          finish(0, s);
        });
        return;
      }
      case 1:
        client.GetMapAsync(id, [&](absl::StatusOr<v1::GetMapResponse> g) {
          absl::Status s = g.status();
          if (g.ok() && g->info().map_id() != id) s = absl::InternalError("another map");
          finish(1, s);
        });
        return;
      default: {
        v1::ValidatePathRequest v;
        v.set_map_id(id);
        v.add_path()->set_x(q.start.x());
        v.mutable_path(0)->set_y(q.start.y());
        v.add_path()->set_x(q.start.x());
        v.mutable_path(1)->set_y(q.start.y() + 1);
        client.ValidatePathAsync(
            v, [&](absl::StatusOr<v1::ValidatePathResponse> r) { finish(2, r.status()); });
      }
    }
  };
  for (int w = 0; w < kInFlight; ++w) issue();
  ASSERT_TRUE(third.WaitForNotificationWithTimeout(absl::Seconds(60)));
  phase = 1;
  const int exit_code = server->Terminate();
  phase = 2;
  auto restarted = ServerProcess::Start({"--map-store", store.path()}, port);
  ASSERT_TRUE(all_done.WaitForNotificationWithTimeout(absl::Seconds(90)));
  EXPECT_EQ(exit_code, 0) << "SIGTERM exits 0";
  ASSERT_NE(restarted, nullptr) << "the server did not restart on port " << port;
  absl::MutexLock lock(&mu);
  std::printf(
      "SIGTERM restart: %d calls (%d PlanPath, %d GetMap, %d ValidatePath OK), %zu "
      "failed, %d completed after the SIGTERM, %d after the old process exited\n",
      kCalls, ok[0], ok[1], ok[2], errors.size(), after_stop, after_exit);
  EXPECT_TRUE(errors.empty()) << errors.size() << " failed, first: " << errors.front();
  EXPECT_EQ(ok[0] + ok[1] + ok[2], kCalls);
  EXPECT_GT(after_exit, 0) << "no call went through the restart";
  EXPECT_EQ(client.stats().reregistrations, 0) << "the map came back from the store";
}

TEST(RestartReplayTest, LoadtestReplayThroughKillNineAndRestartLosesNoRequest) {
  TempDir dir;
  const std::string replay = dir.File("warehouse.replay");
  auto synth = RunCommand({LoadtestBinary(), "synth", "--map", kWarehouse, "--requests", "400",
                           "--seed", "11", "--out", replay});
  ASSERT_EQ(synth.exit_code, 0) << synth.err;
  const std::vector<std::string> flags = {"--map-store", dir.path() + "/store", "--queue", "1024"};
  auto server = ServerProcess::Start(flags);
  ASSERT_NE(server, nullptr);
  const int port = server->port();
  const std::string json = dir.File("report.json");
  // Open loop at 400 req/s for 4 s; the server is killed about 1.5 s in.
  const pid_t pid = testing::Spawn(
      {LoadtestBinary(), "run", "--target", server->address(), "--replay", replay, "--rate", "400",
       "--duration", "4", "--wait-for-ready", "--deadline-ms", "20000", "--quiet", "--json", json},
      dir.File("run.out"), dir.File("run.err"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  server->Kill();
  auto restarted = ServerProcess::Start(flags, port);
  const int rc = testing::WaitFor(pid, std::chrono::seconds(60));
  ASSERT_NE(restarted, nullptr) << "the server did not restart on port " << port;
  ASSERT_EQ(rc, 0) << ReadWholeFile(dir.File("run.err"));
  const nlohmann::json report = nlohmann::json::parse(ReadWholeFile(json));
  std::printf("kill -9 restart under dpnav-loadtest replay: %s\n", report["status"].dump().c_str());
  EXPECT_EQ(report["errors"], nlohmann::json::object()) << report.dump();
  EXPECT_EQ(report["ok"], report["requests"]);
  EXPECT_GE(report["requests"].get<int64_t>(), 1000);
}

}  // namespace
}  // namespace dpnav
