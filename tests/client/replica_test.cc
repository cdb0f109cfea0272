// Replicated servers on loopback: three dpnav-server processes sharing one
// map store; a client with target ipv4:127.0.0.1:P1,127.0.0.1:P2,127.0.0.1:P3
// and round robin. A map registered through one replica is planned on by all
// of them, calls spread over all three, and when one replica is killed
// (SIGKILL) in the middle of a bounded load, gRPC's retries (the client's
// service config) keep the failures of idempotent calls at zero. Also a restart: a
// server killed and restarted on its port under load loses no idempotent call.
#include <atomic>
#include <fstream>
#include <set>

#include "absl/synchronization/notification.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "tests/client/client_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::ReadScenarioQueries;
using dpnav::testing::ServerProcess;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;

std::unique_ptr<Client> Connect(const std::string& target) {
  ClientOptions options;
  options.target = target;
  options.default_deadline = absl::Seconds(30);
  auto client = Client::Create(options);
  EXPECT_TRUE(client.ok()) << client.status();
  return client.ok() ? *std::move(client) : nullptr;
}

constexpr int kCalls = 1500;
constexpr int kInFlight = 32;

struct LoadResult {
  int ok = 0;
  int done_after_event = 0;
  std::vector<std::string> errors;
};

// `kCalls` idempotent calls (PlanPath twice as often as ValidatePath),
// `kInFlight` at a time; `event` runs on this thread once a third are done.
LoadResult RunLoad(Client& client, const std::string& id, const std::vector<ScenarioQuery>& queries,
                   const std::function<void()>& event) {
  std::atomic<int> next{0}, done{0}, ok{0}, done_after_event{0};
  std::atomic<bool> happened{false};
  absl::Notification third, all_done;
  absl::Mutex errors_mu;
  std::vector<std::string> errors;
  auto request = [&](int k) {
    v1::PlanPathRequest r;
    r.set_map_id(id);
    const ScenarioQuery& q = queries[static_cast<size_t>(k) % queries.size()];
    r.mutable_start()->set_x(q.start.x());
    r.mutable_start()->set_y(q.start.y());
    r.mutable_goal()->set_x(q.goal.x());
    r.mutable_goal()->set_y(q.goal.y());
    return r;
  };
  std::function<void()> issue;
  auto finish = [&](const absl::Status& s) {
    if (s.ok()) {
      ok.fetch_add(1);
    } else {
      absl::MutexLock lock(&errors_mu);
      errors.push_back(s.ToString());
    }
    if (happened.load()) done_after_event.fetch_add(1);
    const int n = done.fetch_add(1) + 1;
    if (n == kCalls / 3) third.Notify();
    issue();
    // Last: the locals may go away once this is seen.
    if (n == kCalls) all_done.Notify();
  };
  issue = [&] {
    const int i = next.fetch_add(1);
    if (i >= kCalls) return;
    if (i % 3 != 2) {
      client.PlanPathAsync(request(i), [&](absl::StatusOr<v1::PlanPathResponse> r) {
        absl::Status s = r.status();
        if (r.ok() && r->outcome() != v1::OUTCOME_OK) s = absl::InternalError(r->message());
        finish(s);
      });
      return;
    }
    v1::ValidatePathRequest v;
    v.set_map_id(id);
    v.add_path()->set_x(queries[0].start.x());
    v.mutable_path(0)->set_y(queries[0].start.y());
    v.add_path()->set_x(queries[0].start.x());
    v.mutable_path(1)->set_y(queries[0].start.y() + 1);
    client.ValidatePathAsync(
        v, [&](absl::StatusOr<v1::ValidatePathResponse> r) { finish(r.status()); });
  };
  for (int w = 0; w < kInFlight; ++w) issue();
  EXPECT_TRUE(third.WaitForNotificationWithTimeout(absl::Seconds(60)));
  happened = true;
  event();
  EXPECT_TRUE(all_done.WaitForNotificationWithTimeout(absl::Seconds(90)));
  LoadResult result;
  result.ok = ok.load();
  result.done_after_event = done_after_event.load();
  absl::MutexLock lock(&errors_mu);
  result.errors = errors;
  return result;
}

TEST(ReplicaTest, RoundRobinOverThreeReplicasAndAKilledOneCostsNoIdempotentCall) {
  TempDir store;
  std::vector<std::unique_ptr<ServerProcess>> replicas;
  for (int i = 0; i < 3; ++i) {
    replicas.push_back(ServerProcess::Start({"--map-store", store.path()}));
    ASSERT_NE(replicas.back(), nullptr) << "dpnav-server " << i << " did not start";
  }
  const std::string target = absl::StrCat("ipv4:", replicas[0]->address(), ",",
                                          replicas[1]->address(), ",", replicas[2]->address());
  const auto queries = ReadScenarioQueries(SourcePath("examples/maps/warehouse.scen"));
  ASSERT_GE(queries.size(), 5u);

  // Registered through replica 0 only ...
  auto first = Connect(replicas[0]->address());
  auto reg = first->RegisterMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(reg.ok()) << reg.status();
  const std::string id = reg->map_id();
  auto request = [&](size_t k) {
    v1::PlanPathRequest r;
    r.set_map_id(id);
    const ScenarioQuery& q = queries[k % queries.size()];
    r.mutable_start()->set_x(q.start.x());
    r.mutable_start()->set_y(q.start.y());
    r.mutable_goal()->set_x(q.goal.x());
    r.mutable_goal()->set_y(q.goal.y());
    return r;
  };
  // ... and planned on by every replica (each loads it from the store).
  for (auto& replica : replicas) {
    auto direct = Connect(replica->address());
    auto r = direct->PlanPath(request(0));
    ASSERT_TRUE(r.ok()) << replica->address() << ": " << r.status();
    EXPECT_EQ(r->outcome(), v1::OUTCOME_OK);
  }

  auto client = Connect(target);
  std::set<std::string> answered_by;
  // (Connections come up one by one: ping until all answered, boundedly.)
  for (int i = 0; i < 3000 && answered_by.size() < 3; ++i) {
    auto pong = client->Ping();
    ASSERT_TRUE(pong.ok()) << pong.status();
    answered_by.insert(pong->server_id());
  }
  EXPECT_EQ(answered_by.size(), 3u) << "round robin reaches every replica";

  // A bounded closed-loop load of idempotent calls; replica 1 is killed a
  // third of the way through.
  LoadResult load = RunLoad(*client, id, queries, [&] { replicas[1]->Kill(); });
  EXPECT_TRUE(load.errors.empty())
      << load.errors.size() << " failed, first: " << load.errors.front();
  EXPECT_EQ(load.ok, kCalls);
  EXPECT_GT(load.done_after_event, kCalls / 2);

  // The survivors keep answering and still share the work.
  answered_by.clear();
  for (int i = 0; i < 3000 && (i < 50 || answered_by.size() < 2); ++i) {
    auto pong = client->Ping();
    ASSERT_TRUE(pong.ok()) << pong.status();
    answered_by.insert(pong->server_id());
  }
  EXPECT_EQ(answered_by.size(), 2u);
  auto info = client->GetMap(id);
  EXPECT_TRUE(info.ok()) << info.status();
}

// A restart loses no idempotent call: one server with a store is killed (SIGKILL) under
// load and started again on the same port; with wait_for_ready and the
// retries every idempotent call ends OK.
TEST(RestartTest, ALoadThroughAServerRestartLosesNoIdempotentCall) {
  TempDir store;
  auto server = ServerProcess::Start({"--map-store", store.path()});
  ASSERT_NE(server, nullptr);
  const int port = server->port();
  auto client = Client::Create(dpnav::testing::RestartTolerantOptions(server->address()));
  ASSERT_TRUE(client.ok()) << client.status();
  const auto queries = ReadScenarioQueries(SourcePath("examples/maps/warehouse.scen"));
  auto reg = (*client)->RegisterMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(reg.ok()) << reg.status();
  std::unique_ptr<ServerProcess> restarted;
  LoadResult load = RunLoad(**client, reg->map_id(), queries, [&] {
    server->Kill();
    restarted = ServerProcess::Start({"--map-store", store.path()}, port);
  });
  ASSERT_NE(restarted, nullptr) << "the server did not restart on port " << port;
  EXPECT_TRUE(load.errors.empty())
      << load.errors.size() << " failed, first: " << load.errors.front();
  EXPECT_EQ(load.ok, kCalls);
  EXPECT_GT(load.done_after_event, kCalls / 2);
  // The map came back from the store, not from a re-registration.
  EXPECT_EQ((*client)->stats().reregistrations, 0);
}

}  // namespace
}  // namespace dpnav
