// Server lifecycle and load behaviour, in-process on loopback: restart on the
// same store, torn store files, replicas sharing a store, health transitions,
// graceful shutdown (drain, grace expiry), overload, deadlines that expire in
// the queue, cancellation, and the metrics endpoint.
//
// "Slow" calls are big PlanPaths batches (the work is real planning, made
// long by its size, not by sleeps); the ones meant to run until cancelled
// have 100000 queries.
#include <filesystem>
#include <fstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/synchronization/notification.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

constexpr int kEndless = 100000;

// A world where planning takes measurable time, registered with a coarse
// raster so that preparing it is quick.
std::string RegisterSlowWorld(v1::PathPlanner::Stub& stub) {
  v1::RegisterMapRequest req;
  *req.mutable_map() = RandomRectWorld(120, 2026, "slow");
  req.mutable_options()->set_raster_resolution(40);
  v1::RegisterMapResponse resp;
  auto ctx = Ctx(absl::Seconds(60));
  const grpc::Status s = stub.RegisterMap(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return resp.map_id();
}

v1::PlanPathsRequest Batch(const std::string& id, int n,
                           v1::Planner planner = v1::PLANNER_VISIBILITY) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> x(0, 13000), y(0, 10000);
  std::vector<std::pair<v1::Point, v1::Point>> pairs;
  for (int k = 0; k < 16; ++k) pairs.push_back({P(x(rng), y(rng)), P(x(rng), y(rng))});
  v1::PlanPathsRequest req;
  req.set_map_id(id);
  req.mutable_options()->set_planner(planner);
  for (int k = 0; k < n; ++k) {
    v1::PlanQuery* q = req.add_queries();
    *q->mutable_start() = pairs[k % pairs.size()].first;
    *q->mutable_goal() = pairs[k % pairs.size()].second;
  }
  return req;
}

// One asynchronous PlanPaths call (gRPC's callback client API).
struct AsyncBatch {
  AsyncBatch(v1::PathPlanner::Stub& stub, v1::PlanPathsRequest req,
             absl::Duration timeout = absl::Seconds(60))
      : request(std::move(req)) {
    ctx = Ctx(timeout);
    stub.async()->PlanPaths(ctx.get(), &request, &response, [this](grpc::Status s) {
      status = std::move(s);
      finished_at = absl::Now();
      done.Notify();
    });
  }
  ~AsyncBatch() {
    ctx->TryCancel();
    done.WaitForNotification();
  }
  bool Wait(absl::Duration timeout = absl::Seconds(30)) {
    return done.WaitForNotificationWithTimeout(timeout);
  }

  std::unique_ptr<grpc::ClientContext> ctx;
  v1::PlanPathsRequest request;
  v1::PlanPathsResponse response;
  grpc::Status status;
  absl::Time finished_at;
  absl::Notification done;
};

ServerOptions OneWorker(size_t queue) {
  ServerOptions o = TestOptions();
  o.workers = 1;
  o.queue = queue;
  o.max_batch = kEndless;
  return o;
}

// The number of queries that keep one worker busy for about `target`.
int CalibratedBatchSize(v1::PathPlanner::Stub& stub, const std::string& id, absl::Duration target) {
  double per_query_us = 0;
  for (int round = 0; round < 2; ++round) {  // The first builds the visibility graph.
    v1::PlanPathsResponse resp;
    auto ctx = Ctx(absl::Seconds(60));
    EXPECT_TRUE(stub.PlanPaths(ctx.get(), Batch(id, 32), &resp).ok());
    double total = 0;
    for (const auto& r : resp.results()) total += r.plan_us();
    per_query_us = std::max(total / 32, 1.0);
  }
  return static_cast<int>(
      std::clamp(absl::ToDoubleMicroseconds(target) / per_query_us, 32.0, 50000.0));
}

TEST(ServerRestart, MapsSurviveOnTheSameStore) {
  const std::string dir = TempDir("restart");
  std::vector<std::string> ids;
  std::vector<v1::MapInfo> infos;
  double length = 0;
  {
    ServerOptions o = TestOptions();
    o.map_store = dir;
    auto server = StartServer(o);
    auto stub = Stub(server->address());
    for (const v1::Map& m : {RectWorldMap(), GridMap(), RosMap()}) {
      v1::RegisterMapResponse resp;
      ASSERT_TRUE(Register(*stub, m, &resp).ok());
      ids.push_back(resp.map_id());
      infos.push_back(resp.info());
    }
    v1::PlanPathResponse plan;
    auto ctx = Ctx();
    ASSERT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(ids[0], P(10, 50), P(90, 50)), &plan).ok());
    length = plan.length();
    server->Shutdown();
  }
  // A crashed writer's temporary file and two damaged map files.
  std::ofstream(dir + "/.m_x.123.0.tmp") << "partial";
  std::ofstream(dir + "/m_ffffffffffffffffffffffffffffffff.dpmap") << "not a map file";
  const std::string good = ReadFile(dir + "/" + ids[0] + ".dpmap");
  std::ofstream(dir + "/m_eeeeeeeeeeeeeeeeeeeeeeeeeeeeeeee.dpmap", std::ios::binary)
      << good.substr(0, good.size() / 2);

  ServerOptions o = TestOptions();
  o.map_store = dir;
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::ListMapsResponse list;
  auto c1 = Ctx();
  ASSERT_TRUE(stub->ListMaps(c1.get(), {}, &list).ok());
  std::vector<std::string> listed;
  for (const auto& m : list.maps()) listed.push_back(m.map_id());
  std::vector<std::string> expected = ids;
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(listed, expected);
  for (size_t k = 0; k < ids.size(); ++k) {
    v1::GetMapRequest get;
    get.set_map_id(ids[k]);
    v1::GetMapResponse info;
    auto ctx = Ctx();
    ASSERT_TRUE(stub->GetMap(ctx.get(), get, &info).ok());
    EXPECT_EQ(info.info().name(), infos[k].name());
    EXPECT_EQ(info.info().raster_width(), infos[k].raster_width());
    EXPECT_EQ(info.info().skeleton_vertices(), infos[k].skeleton_vertices());
    EXPECT_FALSE(info.info().cached());  // Prepared on first use, not at start.
  }
  // The damaged files are skipped, not served.
  v1::GetMapRequest get;
  get.set_map_id("m_eeeeeeeeeeeeeeeeeeeeeeeeeeeeeeee");
  v1::GetMapResponse info;
  auto c2 = Ctx();
  EXPECT_EQ(stub->GetMap(c2.get(), get, &info).error_code(), grpc::StatusCode::NOT_FOUND);
  // Planning gives the same answer as before the restart.
  v1::PlanPathResponse plan;
  auto c3 = Ctx();
  ASSERT_TRUE(stub->PlanPath(c3.get(), PlanRequest(ids[0], P(10, 50), P(90, 50)), &plan).ok());
  EXPECT_DOUBLE_EQ(plan.length(), length);
  v1::RegisterMapResponse again;
  ASSERT_TRUE(Register(*stub, GridMap(), &again).ok());
  EXPECT_TRUE(again.already_registered());
  EXPECT_EQ(again.map_id(), ids[1]);
}

TEST(ServerReplicas, ShareOneStore) {
  const std::string dir = TempDir("replicas");
  ServerOptions o = TestOptions();
  o.map_store = dir;
  auto a = StartServer(o);
  auto b = StartServer(o);
  auto sa = Stub(a->address());
  auto sb = Stub(b->address());
  const std::string id = MustRegister(*sa, RectWorldMap());
  // B never saw the registration, but finds the map in the store.
  v1::PlanPathResponse plan;
  auto c1 = Ctx();
  ASSERT_TRUE(sb->PlanPath(c1.get(), PlanRequest(id, P(10, 50), P(90, 50)), &plan).ok());
  EXPECT_EQ(plan.outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(b->registry().Stats().store_loads, 1u);
  v1::RegisterMapResponse again;
  ASSERT_TRUE(Register(*sb, RectWorldMap(), &again).ok());
  EXPECT_TRUE(again.already_registered());
  EXPECT_EQ(again.map_id(), id);
  // A map registered on B shows in A's list.
  const std::string grid = MustRegister(*sb, GridMap());
  v1::ListMapsResponse list;
  auto c2 = Ctx();
  ASSERT_TRUE(sa->ListMaps(c2.get(), {}, &list).ok());
  EXPECT_EQ(list.maps_size(), 2);
  // Deleting through A removes it for B too.
  v1::DeleteMapRequest del;
  del.set_map_id(id);
  v1::DeleteMapResponse unused;
  auto c3 = Ctx();
  ASSERT_TRUE(sa->DeleteMap(c3.get(), del, &unused).ok());
  v1::GetMapRequest get;
  get.set_map_id(id);
  v1::GetMapResponse info;
  auto c4 = Ctx();
  EXPECT_EQ(sb->GetMap(c4.get(), get, &info).error_code(), grpc::StatusCode::NOT_FOUND);
  auto c5 = Ctx();
  ASSERT_TRUE(sb->ListMaps(c5.get(), {}, &list).ok());
  ASSERT_EQ(list.maps_size(), 1);
  EXPECT_EQ(list.maps(0).map_id(), grid);
}

TEST(ServerHealth, NotServingUntilTheStoreIsReadAndWhileShuttingDown) {
  ServerOptions o = TestOptions();
  o.map_store = TempDir("health");
  Server server(o);
  ASSERT_TRUE(server.Listen().ok());
  auto stub = Stub(server.address());
  EXPECT_EQ(Health(server.address()), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  v1::PingResponse pong;
  auto c1 = Ctx();
  EXPECT_EQ(stub->Ping(c1.get(), {}, &pong).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Health(server.address(), "dpnav.v1.PathPlanner"),
            grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  ASSERT_TRUE(server.LoadStore().ok());
  EXPECT_EQ(Health(server.address()), grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_EQ(Health(server.address(), "dpnav.v1.PathPlanner"),
            grpc::health::v1::HealthCheckResponse::SERVING);
  auto c2 = Ctx();
  EXPECT_TRUE(stub->Ping(c2.get(), {}, &pong).ok());
  server.BeginShutdown();
  EXPECT_EQ(Health(server.address()), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(Health(server.address(), "dpnav.v1.PathPlanner"),
            grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  auto c3 = Ctx();
  const grpc::Status refused = stub->Ping(c3.get(), {}, &pong);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_TRUE(absl::StrContains(refused.error_message(), "shutting down"));
  server.Shutdown();
  EXPECT_NE(Health(server.address()), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST(ServerShutdown, DrainsRunningAndQueuedCalls) {
  ServerOptions o = OneWorker(4);
  o.shutdown_grace = absl::Seconds(30);
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  const std::string id = RegisterSlowWorld(*stub);
  const int n = CalibratedBatchSize(*stub, id, absl::Milliseconds(400));
  AsyncBatch running(*stub, Batch(id, n));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().busy == 1; }));
  AsyncBatch queued(*stub, Batch(id, 3));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().queued == 1; }));
  const absl::Time shutdown_at = absl::Now();
  std::thread stopper([&] { server->Shutdown(); });
  ASSERT_TRUE(running.Wait());
  ASSERT_TRUE(queued.Wait());
  stopper.join();
  ASSERT_TRUE(running.status.ok()) << running.status.error_message();
  EXPECT_EQ(running.response.results_size(), n);
  EXPECT_GT(running.finished_at, shutdown_at);  // It was in flight when shutdown began.
  ASSERT_TRUE(queued.status.ok()) << queued.status.error_message();
  EXPECT_EQ(queued.response.results_size(), 3);
  // Afterwards nothing is accepted.
  v1::PingResponse pong;
  auto ctx = Ctx(absl::Seconds(5));
  EXPECT_FALSE(stub->Ping(ctx.get(), {}, &pong).ok());
}

TEST(ServerShutdown, CancelsWhatOutlivesTheGrace) {
  ServerOptions o = OneWorker(4);
  o.shutdown_grace = absl::Milliseconds(300);
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  const std::string id = RegisterSlowWorld(*stub);
  AsyncBatch endless(*stub, Batch(id, kEndless));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().busy == 1; }));
  AsyncBatch queued(*stub, Batch(id, kEndless));
  server->Shutdown();  // Returns once the cancelled calls have stopped.
  ASSERT_TRUE(endless.Wait());
  ASSERT_TRUE(queued.Wait());
  EXPECT_FALSE(endless.status.ok());
  EXPECT_FALSE(queued.status.ok());
  EXPECT_EQ(server->plan_pool().GetStats().busy, 0);
}

TEST(ServerOverload, FullQueueAnswersResourceExhaustedAtOnce) {
  auto server = StartServer(OneWorker(1));
  auto stub = Stub(server->address());
  const std::string id = RegisterSlowWorld(*stub);
  AsyncBatch running(*stub, Batch(id, kEndless));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().busy == 1; }));
  AsyncBatch waiting(*stub, Batch(id, kEndless));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().queued == 1; }));
  // Worker busy, queue full: many more concurrent calls are all refused.
  std::vector<std::unique_ptr<AsyncBatch>> refused;
  for (int k = 0; k < 20; ++k) {
    refused.push_back(std::make_unique<AsyncBatch>(*stub, Batch(id, 1)));
  }
  for (auto& call : refused) {
    ASSERT_TRUE(call->Wait());
    EXPECT_EQ(call->status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_TRUE(absl::StrContains(call->status.error_message(), "queue is full"))
        << call->status.error_message();
  }
  EXPECT_EQ(server->plan_pool().GetStats().rejected, 20u);
  EXPECT_EQ(server->metrics().RpcCount("PlanPaths", "RESOURCE_EXHAUSTED"), 20u);
  // The accepted calls were not disturbed; once they go, the server is free.
  EXPECT_FALSE(running.done.HasBeenNotified());
  EXPECT_FALSE(waiting.done.HasBeenNotified());
  running.ctx->TryCancel();
  waiting.ctx->TryCancel();
  ASSERT_TRUE(running.Wait());
  ASSERT_TRUE(waiting.Wait());
  // The cancelled calls leave the server once a worker reaches them.
  ASSERT_TRUE(WaitFor([&] {
    const WorkerPool::Stats s = server->plan_pool().GetStats();
    return s.busy == 0 && s.queued == 0;
  }));
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  EXPECT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 10), P(12000, 9000)), &plan).ok());
}

TEST(ServerDeadline, ExpiresInTheQueueWithoutPlanning) {
  auto server = StartServer(OneWorker(4));
  auto stub = Stub(server->address());
  const std::string id = RegisterSlowWorld(*stub);
  AsyncBatch running(*stub, Batch(id, kEndless));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().busy == 1; }));
  // Queued behind the endless batch with 150 ms to live; skeleton planner, so
  // that any planning it did would show in the metrics.
  AsyncBatch late(*stub, Batch(id, 1, v1::PLANNER_SKELETON), absl::Milliseconds(150));
  ASSERT_TRUE(late.Wait());
  EXPECT_EQ(late.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(server->plan_pool().GetStats().queued, 1u);  // Still waiting, server side.
  // The server's copy of the deadline (sent as a timeout) ends a little after
  // the client's; let it pass before the worker comes free.
  absl::SleepFor(absl::Milliseconds(100));
  running.ctx->TryCancel();
  ASSERT_TRUE(running.Wait());
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().expired == 1; }));
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().busy == 0; }));
  for (const char* outcome :
       {"OK", "NO_PATH", "START_OCCUPIED", "GOAL_OCCUPIED", "DEADLINE_EXCEEDED", "CANCELLED"}) {
    EXPECT_EQ(server->metrics().PlanCount("skeleton", outcome), 0u) << outcome;
  }
  EXPECT_EQ(server->metrics().RpcCount("PlanPaths", "DEADLINE_EXCEEDED"), 1u);
}

TEST(ServerCancel, StopsPlanningOfACancelledCall) {
  auto server = StartServer(OneWorker(4));
  auto stub = Stub(server->address());
  const std::string id = RegisterSlowWorld(*stub);
  auto planned = [&] {
    uint64_t n = 0;
    for (const char* outcome : {"OK", "NO_PATH", "START_OCCUPIED", "GOAL_OCCUPIED",
                                "START_OUTSIDE_MAP", "GOAL_OUTSIDE_MAP", "CANCELLED"}) {
      n += server->metrics().PlanCount("visibility", outcome);
    }
    return n;
  };
  AsyncBatch call(*stub, Batch(id, kEndless));
  ASSERT_TRUE(WaitFor([&] { return planned() >= 5; }));  // Planning is under way.
  call.ctx->TryCancel();
  ASSERT_TRUE(call.Wait());
  EXPECT_EQ(call.status.error_code(), grpc::StatusCode::CANCELLED);
  // The worker comes free long before the batch could have finished.
  ASSERT_TRUE(WaitFor([&] { return server->plan_pool().GetStats().busy == 0; }));
  EXPECT_LT(planned(), static_cast<uint64_t>(kEndless));
  ASSERT_TRUE(WaitFor([&] { return server->metrics().RpcCount("PlanPaths", "CANCELLED") == 1; }));
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  EXPECT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 10), P(12000, 9000)), &plan).ok());
}

TEST(ServerListen, APortAnotherServerServesIsAnError) {
  auto first = StartServer(TestOptions());
  ServerOptions o = TestOptions();
  o.port = first->port();
  Server second(o);
  const absl::Status s = second.Listen();
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable) << s;
  EXPECT_TRUE(absl::StrContains(s.message(), "cannot listen")) << s;
  // Every new connection still reaches the first server.
  for (int i = 0; i < 8; ++i) {
    auto stub = Stub(first->address());
    v1::PingResponse pong;
    auto ctx = Ctx();
    EXPECT_TRUE(stub->Ping(ctx.get(), {}, &pong).ok());
  }
}

TEST(ServerMetrics, EndpointServesPrometheusText) {
  ServerOptions o = TestOptions();
  o.metrics_port = 0;
  auto server = StartServer(o);
  ASSERT_GT(server->metrics_port(), 0);
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  ASSERT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 50), P(90, 50)), &plan).ok());
  const std::string text = HttpGet(server->metrics_port(), "/metrics");
  EXPECT_TRUE(absl::StartsWith(text, "HTTP/1.0 200 OK\r\n")) << text.substr(0, 200);
  EXPECT_TRUE(absl::StrContains(text, "text/plain; version=0.0.4"));
  for (const char* line :
       {"dpnav_rpc_requests_total{method=\"PlanPath\",code=\"OK\"} 1\n",
        "dpnav_rpc_requests_total{method=\"RegisterMap\",code=\"OK\"} 1\n",
        "dpnav_plans_total{planner=\"visibility\",outcome=\"OK\"} 1\n",
        "dpnav_rpc_latency_seconds_count{method=\"PlanPath\"} 1\n", "dpnav_queue_depth 0\n",
        "dpnav_prepared_maps 1\n", "dpnav_cache_hits_total 1\n", "dpnav_cache_misses_total 0\n",
        "dpnav_registered_maps 1\n", "dpnav_serving 1\n"}) {
    EXPECT_TRUE(absl::StrContains(text, line)) << line;
  }
  EXPECT_TRUE(absl::StrContains(text, "dpnav_cache_bytes "));
  EXPECT_TRUE(absl::StrContains(text, "dpnav_queue_wait_seconds_bucket{le=\"+Inf\"} 1\n"));
  EXPECT_TRUE(absl::StrContains(HttpGet(server->metrics_port(), "/other"), "404"));
}

}  // namespace
}  // namespace dpnav::server
