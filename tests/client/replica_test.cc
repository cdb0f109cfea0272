// Issue 5's topology on loopback: three dpnav-server processes sharing one
// map store; a client with target ipv4:127.0.0.1:P1,127.0.0.1:P2,127.0.0.1:P3
// and round robin. A map registered through one replica is planned on by all
// of them, calls spread over all three, and when one replica is killed
// (SIGKILL) in the middle of a bounded load, gRPC's retries (the client's
// service config) keep the failures of idempotent calls at zero.
#include <atomic>
#include <fstream>
#include <set>

#include "absl/strings/str_split.h"
#include "absl/synchronization/notification.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "tests/client/client_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::ServerProcess;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;

struct Query {
  double sx, sy, gx, gy;
};

std::vector<Query> ReadScen(const std::string& path) {
  std::ifstream in(path);
  std::vector<Query> out;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f = absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (f.size() != 9) continue;
    out.push_back({std::stod(f[4]), std::stod(f[5]), std::stod(f[6]), std::stod(f[7])});
  }
  return out;
}

std::unique_ptr<Client> Connect(const std::string& target) {
  ClientOptions options;
  options.target = target;
  options.default_deadline = absl::Seconds(30);
  auto client = Client::Create(options);
  EXPECT_TRUE(client.ok()) << client.status();
  return client.ok() ? *std::move(client) : nullptr;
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
  const auto queries = ReadScen(SourcePath("examples/maps/warehouse.scen"));
  ASSERT_GE(queries.size(), 5u);

  // Registered through replica 0 only ...
  auto first = Connect(replicas[0]->address());
  auto reg = first->RegisterMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(reg.ok()) << reg.status();
  const std::string id = reg->map_id();
  auto request = [&](size_t k) {
    v1::PlanPathRequest r;
    r.set_map_id(id);
    const Query& q = queries[k % queries.size()];
    r.mutable_start()->set_x(q.sx);
    r.mutable_start()->set_y(q.sy);
    r.mutable_goal()->set_x(q.gx);
    r.mutable_goal()->set_y(q.gy);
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
  for (int i = 0; i < 30; ++i) {
    auto pong = client->Ping();
    ASSERT_TRUE(pong.ok()) << pong.status();
    answered_by.insert(pong->server_id());
  }
  EXPECT_EQ(answered_by.size(), 3u) << "round robin reaches every replica";

  // A bounded closed-loop load of idempotent calls (PlanPath, ValidatePath,
  // GetMap), 32 in flight; replica 1 is killed a third of the way through.
  constexpr int kCalls = 1500;
  constexpr int kInFlight = 32;
  std::atomic<int> next{0}, done{0}, ok{0};
  std::atomic<int> done_after_kill{0};
  std::atomic<bool> killed{false};
  absl::Notification third, all_done;
  absl::Mutex errors_mu;
  std::vector<std::string> errors;
  std::function<void()> issue;
  auto finish = [&](const absl::Status& s) {
    if (s.ok()) {
      ok.fetch_add(1);
    } else {
      absl::MutexLock lock(&errors_mu);
      errors.push_back(s.ToString());
    }
    if (killed.load()) done_after_kill.fetch_add(1);
    const int n = done.fetch_add(1) + 1;
    if (n == kCalls / 3) third.Notify();
    issue();
    // Last: the test's locals may go away once this is seen.
    if (n == kCalls) all_done.Notify();
  };
  issue = [&] {
    const int i = next.fetch_add(1);
    if (i >= kCalls) return;
    switch (i % 3) {
      case 0:
      case 1:
        client->PlanPathAsync(request(static_cast<size_t>(i)),
                              [&](absl::StatusOr<v1::PlanPathResponse> r) {
                                absl::Status s = r.status();
                                if (r.ok() && r->outcome() != v1::OUTCOME_OK) {
                                  s = absl::InternalError(r->message());
                                }
                                finish(s);
                              });
        break;
      default: {
        v1::ValidatePathRequest v;
        v.set_map_id(id);
        v.add_path()->set_x(queries[0].sx);
        v.mutable_path(0)->set_y(queries[0].sy);
        v.add_path()->set_x(queries[0].sx);
        v.mutable_path(1)->set_y(queries[0].sy + 1);
        client->ValidatePathAsync(
            v, [&](absl::StatusOr<v1::ValidatePathResponse> r) { finish(r.status()); });
        break;
      }
    }
  };
  for (int w = 0; w < kInFlight; ++w) issue();
  ASSERT_TRUE(third.WaitForNotificationWithTimeout(absl::Seconds(60)));
  killed = true;
  replicas[1]->Kill();
  ASSERT_TRUE(all_done.WaitForNotificationWithTimeout(absl::Seconds(90)));
  {
    absl::MutexLock lock(&errors_mu);
    EXPECT_TRUE(errors.empty()) << errors.size() << " failed, first: " << errors.front();
  }
  EXPECT_EQ(ok.load(), kCalls);
  EXPECT_GT(done_after_kill.load(), kCalls / 2);

  // The survivors keep answering and still share the work.
  answered_by.clear();
  for (int i = 0; i < 20; ++i) {
    auto pong = client->Ping();
    ASSERT_TRUE(pong.ok()) << pong.status();
    answered_by.insert(pong->server_id());
  }
  EXPECT_EQ(answered_by.size(), 2u);
  auto info = client->GetMap(id);
  EXPECT_TRUE(info.ok()) << info.status();
}

}  // namespace
}  // namespace dpnav
