// dpnav::Client against real in-process servers on loopback: every RPC,
// map files, async calls with hundreds in flight, NOT_FOUND re-registration
// after a restart without a store, deadlines, round robin, bearer token and
// (mutual) TLS with certificates made by openssl at test time.
#include "dpnav/client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <future>
#include <set>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/notification.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "grpcpp/security/server_credentials.h"
#include "grpcpp/server.h"
#include "grpcpp/server_builder.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/client/client_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;
using dpnav::testing::WriteWholeFile;

struct Query {
  double sx, sy, gx, gy, optimal;
};

// The queries of a MovingAI-layout .scen file with world coordinates.
std::vector<Query> ReadScen(const std::string& path) {
  std::ifstream in(path);
  std::vector<Query> out;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f = absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (f.size() != 9) continue;
    out.push_back(
        {std::stod(f[4]), std::stod(f[5]), std::stod(f[6]), std::stod(f[7]), std::stod(f[8])});
  }
  return out;
}

v1::Point P(double x, double y) {
  v1::Point p;
  p.set_x(x);
  p.set_y(y);
  return p;
}

// An in-process server on 127.0.0.1 (port 0: a free one), with a queue deep
// enough for the hundreds of calls the async test keeps in flight.
std::unique_ptr<server::Server> StartServer(server::ServerOptions options, int port = 0) {
  options.queue = 1024;
  return dpnav::testing::StartLoopbackServer(std::move(options), port);
}

std::unique_ptr<Client> Connect(const std::string& target, ClientOptions options = {}) {
  options.target = target;
  options.default_deadline = absl::Seconds(30);
  auto client = Client::Create(options);
  EXPECT_TRUE(client.ok()) << client.status();
  return client.ok() ? *std::move(client) : nullptr;
}

const std::string kWarehouse = SourcePath("examples/maps/warehouse.json");
// Well formed (the server's ids are "m_" and 32 hex digits) but never registered.
const std::string kUnknownId = "m_00000000000000000000000000000000";

class ClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer({});
    ASSERT_NE(server_, nullptr);
    client_ = Connect(server_->address());
    ASSERT_NE(client_, nullptr);
    queries_ = ReadScen(SourcePath("examples/maps/warehouse.scen"));
    ASSERT_GE(queries_.size(), 5u);
  }

  v1::PlanPathRequest Request(const std::string& map_id, const Query& q) {
    v1::PlanPathRequest r;
    r.set_map_id(map_id);
    *r.mutable_start() = P(q.sx, q.sy);
    *r.mutable_goal() = P(q.gx, q.gy);
    return r;
  }

  std::unique_ptr<server::Server> server_;
  std::unique_ptr<Client> client_;
  std::vector<Query> queries_;
};

TEST_F(ClientTest, HealthIsServing) {
  auto health = client_->CheckHealth();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, HealthStatus::kServing);
  EXPECT_STREQ(HealthStatusName(*health), "SERVING");
}

TEST_F(ClientTest, RegisterMapFileIsIdempotentByContent) {
  auto first = client_->RegisterMapFile(kWarehouse);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_FALSE(first->map_id().empty());
  EXPECT_EQ(first->info().kind(), "rect_world");
  EXPECT_EQ(first->info().name(), "warehouse");
  auto again = client_->RegisterMapFile(kWarehouse);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->map_id(), first->map_id());
  EXPECT_TRUE(again->already_registered());
  // Other preparation options are another map.
  v1::PrepareOptions grown;
  grown.set_robot_radius(100);
  auto other = client_->RegisterMapFile(kWarehouse, grown);
  ASSERT_TRUE(other.ok()) << other.status();
  EXPECT_NE(other->map_id(), first->map_id());
}

TEST_F(ClientTest, RegistersMovingAiAndRosMaps) {
  auto grid = client_->RegisterMapFile(SourcePath("examples/maps/small.map"));
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_EQ(grid->info().kind(), "grid");
  EXPECT_EQ(grid->info().max_x() - grid->info().min_x(), 32);

  // A 4 x 3 ROS map: a PGM and a YAML naming it relative to its folder.
  TempDir dir;
  std::string pgm = "P5\n4 3\n255\n";
  for (int i = 0; i < 12; ++i) pgm.push_back(static_cast<char>(i == 5 ? 0 : 254));
  WriteWholeFile(dir.File("tiny.pgm"), pgm);
  WriteWholeFile(dir.File("tiny.yaml"),
                 "image: tiny.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  auto ros = client_->RegisterMapFile(dir.File("tiny.yaml"));
  ASSERT_TRUE(ros.ok()) << ros.status();
  EXPECT_EQ(ros->info().kind(), "grid");
  EXPECT_DOUBLE_EQ(ros->info().min_x(), 1.0);
  EXPECT_DOUBLE_EQ(ros->info().max_x(), 3.0);
  EXPECT_DOUBLE_EQ(ros->info().max_y(), 3.5);
}

TEST(MapFileTest, BadFilesGiveClearErrors) {
  EXPECT_EQ(ReadEncodedMapFile("/nonexistent/world.json").status().code(),
            absl::StatusCode::kNotFound);
  TempDir dir;
  WriteWholeFile(dir.File("notes.txt"), "hello");
  auto txt = ReadEncodedMapFile(dir.File("notes.txt"));
  EXPECT_EQ(txt.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(txt.status().message().find(".txt"), absl::string_view::npos);
  WriteWholeFile(dir.File("noimage.yaml"), "resolution: 0.1\n");
  EXPECT_EQ(ReadEncodedMapFile(dir.File("noimage.yaml")).status().code(),
            absl::StatusCode::kInvalidArgument);
  WriteWholeFile(dir.File("missing.yaml"), "image: nothere.pgm\nresolution: 0.1\n");
  EXPECT_EQ(ReadEncodedMapFile(dir.File("missing.yaml")).status().code(),
            absl::StatusCode::kNotFound);
  WriteWholeFile(dir.File("bad.yaml"), "image: [unclosed\n");
  EXPECT_EQ(ReadEncodedMapFile(dir.File("bad.yaml")).status().code(),
            absl::StatusCode::kInvalidArgument);
  // The encoded form carries the bytes unchanged.
  auto map = ReadEncodedMapFile(kWarehouse);
  ASSERT_TRUE(map.ok());
  EXPECT_EQ(map->encoded().format(), v1::EncodedMap::FORMAT_RECT_WORLD_JSON);
  EXPECT_EQ(map->encoded().data(), dpnav::testing::ReadWholeFile(kWarehouse));
}

TEST_F(ClientTest, PlanValidateListGetDelete) {
  auto reg = client_->RegisterMapFile(kWarehouse);
  ASSERT_TRUE(reg.ok()) << reg.status();
  const std::string id = reg->map_id();

  for (size_t k = 0; k < 3; ++k) {
    const Query& q = queries_[k];
    auto r = client_->PlanPath(Request(id, q));
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_EQ(r->outcome(), v1::OUTCOME_OK) << r->message();
    ASSERT_GE(r->path_size(), 2);
    EXPECT_DOUBLE_EQ(r->path(0).x(), q.sx);
    EXPECT_DOUBLE_EQ(r->path(r->path_size() - 1).y(), q.gy);
    // Never shorter than the exact optimum, and a planner's path.
    EXPECT_GE(r->length(), q.optimal - 1e-3);  // The optimum is rounded to 1e-4.
    EXPECT_LE(r->length(), q.optimal * 1.5);

    v1::ValidatePathRequest v;
    v.set_map_id(id);
    *v.mutable_path() = r->path();
    auto valid = client_->ValidatePath(v);
    ASSERT_TRUE(valid.ok()) << valid.status();
    EXPECT_TRUE(valid->valid()) << valid->message();
    EXPECT_EQ(valid->first_invalid_index(), -1);
  }
  // The straight line of a query whose optimum is longer than it crosses an
  // obstacle, so it is not a valid path.
  for (const Query& q : queries_) {
    const double straight = std::hypot(q.gx - q.sx, q.gy - q.sy);
    if (q.optimal < straight * 1.001) continue;
    v1::ValidatePathRequest v;
    v.set_map_id(id);
    *v.add_path() = P(q.sx, q.sy);
    *v.add_path() = P(q.gx, q.gy);
    auto valid = client_->ValidatePath(v);
    ASSERT_TRUE(valid.ok()) << valid.status();
    EXPECT_FALSE(valid->valid());
    EXPECT_EQ(valid->first_invalid_index(), 0);
    break;
  }

  v1::PlanPathsRequest batch;
  batch.set_map_id(id);
  for (size_t k = 0; k < 5; ++k) {
    v1::PlanQuery* pq = batch.add_queries();
    *pq->mutable_start() = P(queries_[k].sx, queries_[k].sy);
    *pq->mutable_goal() = P(queries_[k].gx, queries_[k].gy);
  }
  auto results = client_->PlanPaths(batch);
  ASSERT_TRUE(results.ok()) << results.status();
  ASSERT_EQ(results->results_size(), 5);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(results->results(k).outcome(), v1::OUTCOME_OK);
    EXPECT_GE(results->results(k).length(), queries_[k].optimal - 1e-3);
  }

  auto list = client_->ListMaps();
  ASSERT_TRUE(list.ok()) << list.status();
  ASSERT_EQ(list->maps_size(), 1);
  EXPECT_EQ(list->maps(0).map_id(), id);
  auto got = client_->GetMap(id);
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->info().name(), "warehouse");

  EXPECT_EQ(client_->stats().remembered_maps, 1);
  ASSERT_TRUE(client_->DeleteMap(id).ok());
  EXPECT_EQ(client_->stats().remembered_maps, 0);
  // Deleted and forgotten: NOT_FOUND comes back, no re-registration.
  EXPECT_EQ(client_->GetMap(id).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(client_->PlanPath(Request(id, queries_[0])).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(client_->stats().reregistrations, 0);
  EXPECT_EQ(client_->DeleteMap(id).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(ClientTest, HundredsOfAsyncCallsInFlightOnOneChannel) {
  auto reg = client_->RegisterMapFile(kWarehouse);
  ASSERT_TRUE(reg.ok()) << reg.status();
  constexpr int kCalls = 400;
  std::atomic<int> ok{0}, failed{0}, done{0};
  std::atomic<int64_t> max_in_flight{0};
  absl::Notification all_done;
  for (int i = 0; i < kCalls; ++i) {
    client_->PlanPathAsync(Request(reg->map_id(), queries_[i % queries_.size()]),
                           [&](absl::StatusOr<v1::PlanPathResponse> r) {
                             (r.ok() && r->outcome() == v1::OUTCOME_OK ? ok : failed).fetch_add(1);
                             if (done.fetch_add(1) + 1 == kCalls) all_done.Notify();
                           });
    max_in_flight = std::max(max_in_flight.load(), client_->stats().in_flight);
  }
  ASSERT_TRUE(all_done.WaitForNotificationWithTimeout(absl::Seconds(120)));
  EXPECT_EQ(ok.load(), kCalls);
  EXPECT_EQ(failed.load(), 0);
  EXPECT_EQ(client_->options().channels, 1);
  // Sending does not wait for replies: far more than one call was in flight.
  EXPECT_GT(max_in_flight.load(), 1);
  EXPECT_EQ(client_->stats().calls_started, kCalls);

  // Futures over the same calls.
  std::vector<std::future<absl::StatusOr<v1::PlanPathResponse>>> futures;
  for (int i = 0; i < 50; ++i) {
    futures.push_back(client_->PlanPathFuture(Request(reg->map_id(), queries_[i % 3])));
  }
  for (auto& f : futures) {
    auto r = f.get();
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_EQ(r->outcome(), v1::OUTCOME_OK);
  }
  // Every async kind completes with the same results as the blocking call.
  std::promise<absl::StatusOr<v1::ListMapsResponse>> list;
  client_->ListMapsAsync([&](absl::StatusOr<v1::ListMapsResponse> r) { list.set_value(r); });
  auto listed = list.get_future().get();
  ASSERT_TRUE(listed.ok());
  EXPECT_EQ(listed->maps_size(), 1);
  std::promise<absl::StatusOr<v1::GetMapResponse>> get;
  client_->GetMapAsync(kUnknownId, [&](absl::StatusOr<v1::GetMapResponse> r) { get.set_value(r); });
  EXPECT_EQ(get.get_future().get().status().code(), absl::StatusCode::kNotFound);
}

// A TCP socket bound to a free loopback port (*port), listening when
// `listen`; -1 on failure. The caller closes it.
int LoopbackSocket(bool listen, int* port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      (listen && ::listen(fd, 64) != 0) ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    return -1;
  }
  *port = ntohs(addr.sin_port);
  return fd;
}

// A listening socket that never speaks HTTP/2: calls to it can only end by
// their deadline, which the client always sets.
TEST(ClientDeadlineTest, EveryCallEndsByItsDeadline) {
  int port = 0;
  const int fd = LoopbackSocket(/*listen=*/true, &port);
  ASSERT_GE(fd, 0);
  ClientOptions options;
  options.target = absl::StrCat("127.0.0.1:", port);
  options.default_deadline = absl::Milliseconds(300);
  auto client = Client::Create(options);
  ASSERT_TRUE(client.ok());
  // The default deadline, blocking and async.
  EXPECT_EQ((*client)->ListMaps().status().code(), absl::StatusCode::kDeadlineExceeded);
  std::promise<absl::Status> p;
  (*client)->ListMapsAsync(
      [&](absl::StatusOr<v1::ListMapsResponse> r) { p.set_value(r.status()); });
  EXPECT_EQ(p.get_future().get().code(), absl::StatusCode::kDeadlineExceeded);
  // A per-call deadline.
  CallOptions call;
  call.timeout = absl::Milliseconds(100);
  v1::PlanPathRequest req;
  req.set_map_id(kUnknownId);
  EXPECT_EQ((*client)->PlanPath(req, call).status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ((*client)->CheckHealth("", call).status().code(), absl::StatusCode::kDeadlineExceeded);
  ::close(fd);
}

TEST_F(ClientTest, UnknownMapIsNotFoundWithoutReregistration) {
  auto r = client_->PlanPath(Request(kUnknownId, queries_[0]));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(client_->stats().reregistrations, 0);
}

// A server on a fixed port, a client that registered the warehouse on it and
// planned once; the tests then restart the server on the same port.
class ClientRestartTest : public ::testing::Test {
 protected:
  void StartAndRegister(ClientOptions options = {}) {
    auto queries = ReadScen(SourcePath("examples/maps/warehouse.scen"));
    ASSERT_FALSE(queries.empty());
    first_ = StartServer({});
    ASSERT_NE(first_, nullptr);
    port_ = first_->port();
    client_ = Connect(first_->address(), options);
    ASSERT_NE(client_, nullptr);
    auto reg = client_->RegisterMapFile(kWarehouse);
    ASSERT_TRUE(reg.ok()) << reg.status();
    map_id_ = reg->map_id();
    req_.set_map_id(map_id_);
    *req_.mutable_start() = P(queries[0].sx, queries[0].sy);
    *req_.mutable_goal() = P(queries[0].gx, queries[0].gy);
    ASSERT_TRUE(client_->PlanPath(req_).ok());
  }

  std::unique_ptr<server::Server> first_;
  int port_ = 0;
  std::unique_ptr<Client> client_;
  std::string map_id_;
  v1::PlanPathRequest req_;
};

TEST_F(ClientRestartTest, ReregistersOnceAfterAServerRestartWithoutStore) {
  ASSERT_NO_FATAL_FAILURE(StartAndRegister());
  auto& first = first_;
  const int port = port_;
  auto& client = client_;
  const v1::PlanPathRequest& req = req_;

  // The server restarts on the same port with no store: the map is gone.
  first.reset();
  auto second = StartServer({}, port);
  ASSERT_NE(second, nullptr);
  ClientOptions fresh_options;
  auto other = Connect(second->address(), fresh_options);
  // A client that never registered the map just gets NOT_FOUND ...
  EXPECT_EQ(other->PlanPath(req).status().code(), absl::StatusCode::kNotFound);
  // ... while the registering client registers it again, once, and succeeds.
  auto r = client->PlanPath(req);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(client->stats().reregistrations, 1);
  EXPECT_TRUE(other->GetMap(map_id_).ok());

  // Again, with many async calls at once: they share re-registrations and
  // all succeed.
  second.reset();
  auto third = StartServer({}, port);
  ASSERT_NE(third, nullptr);
  constexpr int kCalls = 60;
  std::atomic<int> ok{0}, done{0};
  absl::Notification all_done;
  for (int i = 0; i < kCalls; ++i) {
    client->PlanPathAsync(req, [&](absl::StatusOr<v1::PlanPathResponse> res) {
      if (res.ok() && res->outcome() == v1::OUTCOME_OK) ok.fetch_add(1);
      if (done.fetch_add(1) + 1 == kCalls) all_done.Notify();
    });
  }
  ASSERT_TRUE(all_done.WaitForNotificationWithTimeout(absl::Seconds(120)));
  EXPECT_EQ(ok.load(), kCalls);
  const int64_t rereg = client->stats().reregistrations - 1;
  EXPECT_GE(rereg, 1);
  EXPECT_LE(rereg, kCalls);

  // With re-registration off, NOT_FOUND is returned as is.
  third.reset();
  auto fourth = StartServer({}, port);
  ASSERT_NE(fourth, nullptr);
  ClientOptions no_rereg;
  no_rereg.reregister_on_not_found = false;
  auto strict = Connect(fourth->address(), no_rereg);
  ASSERT_TRUE(strict->RegisterMapFile(kWarehouse).ok());
  fourth.reset();
  auto fifth = StartServer({}, port);
  ASSERT_NE(fifth, nullptr);
  EXPECT_EQ(strict->PlanPath(req).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(strict->stats().reregistrations, 0);
}

// A server that is gone for longer than gRPC's retries last (their backoff
// adds up to at most 50 + 100 + 200 + 400 ms): idempotent calls wait for it to
// come back (ClientOptions::reconnect_wait), blocking and async; a PlanPath
// whose map the new server lacks is then re-registered.
TEST_F(ClientRestartTest, CallsWaitForAServerThatComesBack) {
  ClientOptions options;
  options.reconnect_wait = absl::Seconds(10);
  ASSERT_NO_FATAL_FAILURE(StartAndRegister(options));
  const int port = port_;
  auto& client = client_;
  const v1::PlanPathRequest& req = req_;

  first_.reset();
  std::unique_ptr<server::Server> second;
  std::thread restarter([&] {
    absl::SleepFor(absl::Milliseconds(1500));
    second = StartServer({}, port);
  });
  std::promise<absl::StatusOr<v1::PlanPathResponse>> planned;
  client->PlanPathAsync(
      req, [&](absl::StatusOr<v1::PlanPathResponse> r) { planned.set_value(std::move(r)); },
      CallOptions{absl::Seconds(30)});
  v1::PingRequest ping;
  ping.set_payload("back");
  auto pong = client->Ping(ping, CallOptions{absl::Seconds(30)});
  restarter.join();
  // The async call's result before any assertion can return (its callback
  // writes to `planned`, a local).
  auto result = planned.get_future().get();
  ASSERT_NE(second, nullptr) << "no server on port " << port;
  ASSERT_TRUE(pong.ok()) << pong.status();
  EXPECT_EQ(pong->payload(), "back");
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(client->stats().reregistrations, 1);
}

// A target that never answered is not waited for: with a wait longer than
// the deadline, waiting would end in DEADLINE_EXCEEDED.
TEST(ClientReconnectTest, ATargetThatNeverAnsweredIsNotWaitedFor) {
  // Bound but not listening: connections are refused.
  int port = 0;
  const int fd = LoopbackSocket(/*listen=*/false, &port);
  ASSERT_GE(fd, 0);
  ClientOptions options;
  options.target = absl::StrCat("127.0.0.1:", port);
  options.reconnect_wait = absl::Seconds(60);
  auto client = Client::Create(options);
  ASSERT_TRUE(client.ok());
  auto pong = (*client)->Ping({}, CallOptions{absl::Seconds(10)});
  EXPECT_EQ(pong.status().code(), absl::StatusCode::kUnavailable) << pong.status();
  std::promise<absl::Status> async;
  (*client)->ListMapsAsync(
      [&](absl::StatusOr<v1::ListMapsResponse> r) { async.set_value(r.status()); },
      CallOptions{absl::Seconds(10)});
  EXPECT_EQ(async.get_future().get().code(), absl::StatusCode::kUnavailable);
  ::close(fd);
}

TEST(ClientRoundRobinTest, SpreadsCallsOverEveryAddress) {
  auto a = StartServer({});
  auto b = StartServer({});
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  auto client = Connect(absl::StrCat("ipv4:127.0.0.1:", a->port(), ",127.0.0.1:", b->port()));
  std::set<std::string> replicas;
  // (Connections come up one by one: ping until both answered, boundedly.)
  for (int i = 0; i < 3000 && replicas.size() < 2; ++i) {
    auto pong = client->Ping();
    ASSERT_TRUE(pong.ok()) << pong.status();
    replicas.insert(pong->server_id());
  }
  EXPECT_EQ(replicas.size(), 2u);
  // pick_first sticks to one.
  ClientOptions first;
  first.lb_policy = "pick_first";
  auto sticky =
      Connect(absl::StrCat("ipv4:127.0.0.1:", a->port(), ",127.0.0.1:", b->port()), first);
  std::set<std::string> one;
  for (int i = 0; i < 50; ++i) one.insert(sticky->Ping()->server_id());
  EXPECT_EQ(one.size(), 1u);
}

TEST(ClientOptionsTest, RejectsBadOptions) {
  ClientOptions o;
  o.channels = 0;
  EXPECT_EQ(Client::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.target = "";
  EXPECT_EQ(Client::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.default_deadline = absl::ZeroDuration();
  EXPECT_EQ(Client::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.tls.enabled = true;
  o.tls.client_cert_pem = "x";
  EXPECT_EQ(Client::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.lb_policy = "random";
  EXPECT_EQ(Client::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  o = {};
  o.bearer_token = "a\nb";
  EXPECT_EQ(Client::Create(o).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(TlsOptions::FromFiles("/nonexistent/ca.pem").status().code(),
            absl::StatusCode::kNotFound);
}

TEST(ClientOptionsTest, ServiceConfigRetriesIdempotentCallsOnly) {
  ClientOptions o;
  auto config = nlohmann::json::parse(ServiceConfigJson(o));
  EXPECT_EQ(config["loadBalancingConfig"][0].begin().key(), "round_robin");
  const auto& mc = config["methodConfig"];
  ASSERT_EQ(mc.size(), 1u);
  std::set<std::string> methods;
  for (const auto& n : mc[0]["name"]) {
    EXPECT_EQ(n["service"], "dpnav.v1.PathPlanner");
    methods.insert(n["method"]);
  }
  EXPECT_EQ(methods,
            (std::set<std::string>{"PlanPath", "PlanPaths", "ValidatePath", "GetMap", "ListMaps",
                                   "RegisterMap", "Ping", "RenderPath", "PlanFleet"}));
  const auto& retry = mc[0]["retryPolicy"];
  EXPECT_EQ(retry["maxAttempts"], 5);
  EXPECT_EQ(retry["retryableStatusCodes"],
            nlohmann::json::array({"UNAVAILABLE", "CANCELLED", "RESOURCE_EXHAUSTED"}));
  EXPECT_EQ(retry["initialBackoff"], "0.050s");
  o.retry.max_attempts = 1;
  EXPECT_TRUE(nlohmann::json::parse(ServiceConfigJson(o))["methodConfig"].empty());
}

// A stand-in server (not dpnav's: it cannot be made to do this on demand)
// whose Ping answers CANCELLED to its first `cancels` calls, as gRPC core does
// for a call that reaches a server as it shuts down (grpc/grpc#41785).
class CancellingPingService final : public v1::PathPlanner::CallbackService {
 public:
  explicit CancellingPingService(int cancels) : cancels_(cancels) {}
  grpc::ServerUnaryReactor* Ping(grpc::CallbackServerContext* ctx, const v1::PingRequest* request,
                                 v1::PingResponse* response) override {
    grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
    if (calls_.fetch_add(1) < cancels_) {
      reactor->Finish(grpc::Status(grpc::StatusCode::CANCELLED, "CANCELLED"));
    } else {
      response->set_payload(request->payload());
      reactor->Finish(grpc::Status::OK);
    }
    return reactor;
  }
  int calls() const { return calls_.load(); }

 private:
  const int cancels_;
  std::atomic<int> calls_{0};
};

TEST(ClientRetryTest, ACancelledSentByTheServerIsRetried) {
  for (const int max_attempts : {5, 1}) {
    CancellingPingService service(/*cancels=*/2);
    int port = 0;
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&service);
    std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
    ASSERT_NE(server, nullptr);
    ASSERT_GT(port, 0);
    ClientOptions o;
    o.target = absl::StrCat("127.0.0.1:", port);
    o.retry.max_attempts = max_attempts;
    o.retry.initial_backoff = absl::Milliseconds(1);
    auto client = Client::Create(o);
    ASSERT_TRUE(client.ok()) << client.status();
    v1::PingRequest ping;
    ping.set_payload("x");
    auto pong = (*client)->Ping(ping, CallOptions{absl::Seconds(10)});
    if (max_attempts > 1) {
      ASSERT_TRUE(pong.ok()) << pong.status();
      EXPECT_EQ(pong->payload(), "x");
      EXPECT_EQ(service.calls(), 3);
    } else {
      // Without retries the server's CANCELLED reaches the caller as it is.
      EXPECT_EQ(pong.status().code(), absl::StatusCode::kCancelled) << pong.status();
      EXPECT_EQ(service.calls(), 1);
    }
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(5));
  }
}

TEST(ClientAuthTest, BearerTokenIsSentOnEveryCall) {
  server::ServerOptions options;
  options.auth_token = "s3cret-token";
  auto server = StartServer(options);
  ASSERT_NE(server, nullptr);
  auto anonymous = Connect(server->address());
  auto wrong_options = ClientOptions{};
  wrong_options.bearer_token = "wrong";
  auto wrong = Connect(server->address(), wrong_options);
  ClientOptions right_options;
  right_options.bearer_token = "s3cret-token";
  auto right = Connect(server->address(), right_options);
  EXPECT_EQ(anonymous->RegisterMapFile(kWarehouse).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(wrong->RegisterMapFile(kWarehouse).status().code(), absl::StatusCode::kUnauthenticated);
  auto reg = right->RegisterMapFile(kWarehouse);
  ASSERT_TRUE(reg.ok()) << reg.status();
  EXPECT_EQ(anonymous->DeleteMap(reg->map_id()).status().code(),
            absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(right->DeleteMap(reg->map_id()).ok());
}

// Certificates for the TLS tests, made with the openssl command line.
class Certificates {
 public:
  bool Make() {
    if (::access("/usr/bin/openssl", X_OK) != 0) return false;
    const std::string ec = "ec:" + dir_.File("ec.param");
    if (!Run({"ecparam", "-name", "prime256v1", "-out", dir_.File("ec.param")})) return false;
    if (!Run({"req", "-x509", "-newkey", ec, "-nodes", "-keyout", File("ca.key"), "-out",
              File("ca.pem"), "-days", "2", "-subj", "/CN=dpnav test CA"})) {
      return false;
    }
    // An unrelated CA, for a client that does not trust the server.
    if (!Run({"req", "-x509", "-newkey", ec, "-nodes", "-keyout", File("other.key"), "-out",
              File("other.pem"), "-days", "2", "-subj", "/CN=another CA"})) {
      return false;
    }
    return Leaf("server",
                "subjectAltName=DNS:localhost,IP:127.0.0.1\n"
                "extendedKeyUsage=serverAuth\n") &&
           Leaf("client", "extendedKeyUsage=clientAuth\n");
  }
  std::string File(const std::string& name) const { return dir_.File(name); }

 private:
  bool Leaf(const std::string& name, const std::string& ext) {
    WriteWholeFile(File(name + ".ext"), ext);
    return Run({"req", "-newkey", "ec:" + File("ec.param"), "-nodes", "-keyout",
                File(name + ".key"), "-out", File(name + ".csr"), "-subj", "/CN=" + name}) &&
           Run({"x509", "-req", "-in", File(name + ".csr"), "-CA", File("ca.pem"), "-CAkey",
                File("ca.key"), "-CAcreateserial", "-out", File(name + ".pem"), "-days", "2",
                "-extfile", File(name + ".ext")});
  }
  bool Run(std::vector<std::string> args) {
    args.insert(args.begin(), "/usr/bin/openssl");
    auto r = RunCommand(args, std::chrono::seconds(30));
    if (r.exit_code != 0) ADD_FAILURE() << "openssl failed: " << r.err;
    return r.exit_code == 0;
  }
  TempDir dir_;
};

TEST(ClientTlsTest, TlsAndMutualTls) {
  Certificates certs;
  if (!certs.Make()) GTEST_SKIP() << "openssl is not available";
  server::ServerOptions options;
  options.tls_cert = certs.File("server.pem");
  options.tls_key = certs.File("server.key");
  auto server = StartServer(options);
  ASSERT_NE(server, nullptr);
  const std::string target = absl::StrCat("127.0.0.1:", server->port());

  auto tls = TlsOptions::FromFiles(certs.File("ca.pem"));
  ASSERT_TRUE(tls.ok()) << tls.status();
  ClientOptions secure;
  secure.tls = *tls;
  auto client = Connect(target, secure);
  auto list = client->ListMaps();
  EXPECT_TRUE(list.ok()) << list.status();
  // The same through the name in the certificate.
  secure.tls.server_name_override = "localhost";
  EXPECT_TRUE(Connect(target, secure)->ListMaps().ok());
  // Plaintext cannot talk to a TLS server.
  ClientOptions plain;
  plain.default_deadline = absl::Seconds(3);
  plain.retry.max_attempts = 1;
  EXPECT_FALSE(Connect(target, plain)->ListMaps(CallOptions{absl::Seconds(3)}).ok());
  // A client that does not trust the CA is refused.
  ClientOptions untrusting;
  untrusting.tls.enabled = true;
  untrusting.tls.root_ca_pem = dpnav::testing::ReadWholeFile(certs.File("other.pem"));
  untrusting.retry.max_attempts = 1;
  EXPECT_FALSE(Connect(target, untrusting)->ListMaps(CallOptions{absl::Seconds(3)}).ok());
  server.reset();

  // Mutual TLS: the server asks for a client certificate signed by the CA.
  options.tls_client_ca = certs.File("ca.pem");
  auto mtls_server = StartServer(options);
  ASSERT_NE(mtls_server, nullptr);
  const std::string mtls_target = absl::StrCat("127.0.0.1:", mtls_server->port());
  ClientOptions no_cert = secure;
  no_cert.retry.max_attempts = 1;
  EXPECT_FALSE(Connect(mtls_target, no_cert)->ListMaps(CallOptions{absl::Seconds(3)}).ok());
  auto with_cert = TlsOptions::FromFiles(certs.File("ca.pem"), certs.File("client.pem"),
                                         certs.File("client.key"));
  ASSERT_TRUE(with_cert.ok()) << with_cert.status();
  ClientOptions mutual;
  mutual.tls = *with_cert;
  auto mutual_list = Connect(mtls_target, mutual)->ListMaps();
  EXPECT_TRUE(mutual_list.ok()) << mutual_list.status();
}

}  // namespace
}  // namespace dpnav
