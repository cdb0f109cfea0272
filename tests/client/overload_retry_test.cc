// The client's retry of an overload rejection, on two real in-process servers
// on loopback: replica A has one worker and no queue, and that worker is kept
// busy by a batch that runs until cancelled, so every call A gets is refused
// at once with RESOURCE_EXHAUSTED ("queue is full") and a pushback. A client
// balancing round robin over A and B still gets every idempotent call
// answered OK: gRPC resends the refused ones after the pushback, and the
// resend is a fresh pick that reaches B. A RESOURCE_EXHAUSTED for a limit the
// request breaks (a batch over --max-batch) is not resent: the server counts
// exactly one such call.
#include <memory>
#include <set>
#include <string>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "dpnav/client.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/client/client_test_util.h"
#include "tests/server/server_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::ReadScenarioQueries;
using dpnav::testing::SourcePath;
using dpnav::testing::StartLoopbackServer;

constexpr int kEndless = 100000;  // Queries: runs until cancelled.
constexpr int kCalls = 40;
constexpr absl::Duration kPushback = absl::Milliseconds(20);  // The server's.

std::unique_ptr<Client> Connect(const std::string& target) {
  ClientOptions options = dpnav::testing::TargetOptions(target);
  options.default_deadline = absl::Seconds(30);
  auto client = Client::Create(options);
  EXPECT_TRUE(client.ok()) << client.status();
  return client.ok() ? *std::move(client) : nullptr;
}

// A PlanPaths call straight to one server (no client library, no retries)
// that keeps its one worker busy until cancelled.
struct BusyWorker {
  BusyWorker(const std::string& address, v1::PlanPathsRequest req) : request(std::move(req)) {
    channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
    stub = v1::PathPlanner::NewStub(channel);
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    stub->async()->PlanPaths(&ctx, &request, &response, [this](grpc::Status s) {
      status = std::move(s);
      done.Notify();
    });
  }
  ~BusyWorker() {
    ctx.TryCancel();
    done.WaitForNotification();
  }
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::PathPlanner::Stub> stub;
  grpc::ClientContext ctx;
  v1::PlanPathsRequest request;
  v1::PlanPathsResponse response;
  grpc::Status status;
  absl::Notification done;
};

bool WaitUntil(const std::function<bool()>& condition) {
  const absl::Time end = absl::Now() + absl::Seconds(30);
  while (absl::Now() < end) {
    if (condition()) return true;
    absl::SleepFor(absl::Milliseconds(5));
  }
  return false;
}

TEST(OverloadRetryTest, AFullQueueIsRetriedOnAnotherReplicaAndALimitIsNot) {
  server::ServerOptions tiny;
  tiny.workers = 1;
  tiny.queue = 0;
  tiny.max_batch = kEndless;
  tiny.shutdown_grace = absl::Milliseconds(200);
  auto a = StartLoopbackServer(tiny);
  ASSERT_NE(a, nullptr);
  auto b = StartLoopbackServer();
  ASSERT_NE(b, nullptr);

  // Both replicas hold the warehouse map (ids are content hashes: the same).
  const auto queries = ReadScenarioQueries(SourcePath("examples/maps/warehouse.scen"));
  ASSERT_FALSE(queries.empty());
  std::string id;
  for (auto* replica : {a.get(), b.get()}) {
    auto direct = Connect(replica->address());
    auto reg = direct->RegisterMapFile(SourcePath("examples/maps/warehouse.json"));
    ASSERT_TRUE(reg.ok()) << reg.status();
    if (!id.empty()) {
      ASSERT_EQ(reg->map_id(), id);
    }
    id = reg->map_id();
  }

  // A's only worker plans a batch that does not end; its queue holds none.
  std::string slow_id;
  {
    auto direct = Connect(a->address());
    v1::RegisterMapRequest req;
    *req.mutable_map() = server::testing::RandomRectWorld(120, 2026, "slow");
    req.mutable_options()->set_raster_resolution(40);
    auto reg = direct->RegisterMap(req);
    ASSERT_TRUE(reg.ok()) << reg.status();
    slow_id = reg->map_id();
  }
  v1::PlanPathsRequest endless;
  endless.set_map_id(slow_id);
  endless.mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
  for (int k = 0; k < kEndless; ++k) {
    v1::PlanQuery* q = endless.add_queries();
    q->mutable_start()->set_x(100 + k % 7);
    q->mutable_start()->set_y(100);
    q->mutable_goal()->set_x(12900);
    q->mutable_goal()->set_y(9900 - k % 11);
  }
  BusyWorker busy(a->address(), std::move(endless));
  ASSERT_TRUE(WaitUntil([&] { return a->plan_pool().GetStats().busy == 1; }));

  // Round robin over A and B; Ping (no worker needed) until both answered,
  // so that both connections are up before the planning calls.
  auto client = Connect(absl::StrCat("ipv4:", a->address(), ",", b->address()));
  std::set<std::string> answered_by;
  for (int i = 0; i < 3000 && answered_by.size() < 2; ++i) {
    auto pong = client->Ping();
    ASSERT_TRUE(pong.ok()) << pong.status();
    answered_by.insert(pong->server_id());
  }
  ASSERT_EQ(answered_by.size(), 2u);

  const absl::Time start = absl::Now();
  int ok = 0;
  for (int k = 0; k < kCalls; ++k) {
    v1::PlanPathRequest r;
    r.set_map_id(id);
    const ScenarioQuery& q = queries[static_cast<size_t>(k) % queries.size()];
    r.mutable_start()->set_x(q.start.x());
    r.mutable_start()->set_y(q.start.y());
    r.mutable_goal()->set_x(q.goal.x());
    r.mutable_goal()->set_y(q.goal.y());
    auto path = client->PlanPath(r);
    EXPECT_TRUE(path.ok()) << "call " << k << ": " << path.status();
    if (path.ok()) ++ok;
  }
  const absl::Duration elapsed = absl::Now() - start;
  EXPECT_EQ(ok, kCalls);
  // A refused its share (round robin sends it every other first attempt),
  // B answered every call, and each refused call waited out the pushback.
  const uint64_t refused = a->plan_pool().GetStats().rejected;
  EXPECT_GE(refused, 1u);
  EXPECT_EQ(a->metrics().RpcCount("PlanPath", "RESOURCE_EXHAUSTED"), refused);
  EXPECT_EQ(a->metrics().RpcCount("PlanPath", "OK"), 0u);
  EXPECT_EQ(b->metrics().RpcCount("PlanPath", "OK"), static_cast<uint64_t>(kCalls));
  EXPECT_GE(elapsed, kPushback * static_cast<double>(refused) * 0.9) << refused << " refused calls";
  EXPECT_FALSE(busy.done.HasBeenNotified()) << "A's worker stayed busy";

  // A limit, not an overload: B refuses a batch over its --max-batch once,
  // and the client does not send it again.
  auto to_b = Connect(b->address());
  v1::PlanPathsRequest too_big;
  too_big.set_map_id(id);
  for (int k = 0; k <= b->options().max_batch; ++k) {
    v1::PlanQuery* q = too_big.add_queries();
    q->mutable_start()->set_x(queries[0].start.x());
    q->mutable_start()->set_y(queries[0].start.y());
    q->mutable_goal()->set_x(queries[0].goal.x());
    q->mutable_goal()->set_y(queries[0].goal.y());
  }
  auto refused_batch = to_b->PlanPaths(too_big);
  EXPECT_EQ(refused_batch.status().code(), absl::StatusCode::kResourceExhausted)
      << refused_batch.status();
  EXPECT_EQ(b->metrics().RpcCount("PlanPaths", "RESOURCE_EXHAUSTED"), 1u);
}

}  // namespace
}  // namespace dpnav
