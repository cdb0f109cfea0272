// The PathPlanner RPCs against an in-process server on loopback: every map
// format, ids, planning, batches, validation, map administration, planning
// outcomes, the malformed-request table, the bearer token, the recorder and
// the prepared-map cache.
#include <cmath>
#include <fstream>
#include <thread>

#include "absl/strings/match.h"
#include "core/planning/geometry.h"
#include "dpnav/v1/record.pb.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "grpcpp/generic/generic_stub.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/param_name.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

Polyline ToPolyline(const google::protobuf::RepeatedPtrField<v1::Point>& path) {
  Polyline out;
  for (const v1::Point& p : path) out.emplace_back(p.x(), p.y());
  return out;
}

class ServerRpcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerOptions o = TestOptions();
    o.max_batch = 50;
    o.max_path_points = 1000;
    server_ = StartServer(o);
    stub_ = Stub(server_->address());
  }

  v1::ValidatePathResponse Validate(const std::string& id, const std::vector<v1::Point>& path,
                                    std::optional<double> radius = std::nullopt,
                                    grpc::Status* status = nullptr) {
    v1::ValidatePathRequest req;
    req.set_map_id(id);
    for (const v1::Point& p : path) *req.add_path() = p;
    if (radius) req.set_robot_radius(*radius);
    v1::ValidatePathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub_->ValidatePath(ctx.get(), req, &resp);
    if (status != nullptr) {
      *status = s;
    } else {
      EXPECT_TRUE(s.ok()) << s.error_message();
    }
    return resp;
  }

  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
};

TEST_F(ServerRpcTest, RegistersEveryFormatWithFigures) {
  struct Case {
    v1::Map map;
    const char* kind;
  };
  v1::Map movingai = MovingAiMap("bar");
  movingai.mutable_encoded()->set_data(
      "type octile\nheight 3\nwidth 5\nmap\n.....\n.@@@.\n.....\n");
  v1::Map json = RectWorldJsonMap();
  json.set_name("json");
  json.mutable_encoded()->set_data(
      R"({"name": "j", "width": 50, "height": 40, "obstacles": [{"min_x": 10, "min_y": 10,
          "max_x": 20, "max_y": 30}]})");
  const std::vector<Case> cases = {{RectWorldMap(), "rect_world"},
                                   {GridMap(), "grid"},
                                   {movingai, "grid"},
                                   {RosMap(), "grid"},
                                   {json, "rect_world"},
                                   {testing::RandomRectWorld(10, 5), "rect_world"}};
  std::set<std::string> ids;
  for (const Case& c : cases) {
    v1::RegisterMapResponse resp;
    const grpc::Status s = Register(*stub_, c.map, &resp);
    ASSERT_TRUE(s.ok()) << c.map.name() << ": " << s.error_message();
    EXPECT_TRUE(IsWellFormedMapId(resp.map_id()));
    EXPECT_FALSE(resp.already_registered());
    EXPECT_EQ(resp.info().map_id(), resp.map_id());
    EXPECT_EQ(resp.info().kind(), c.kind);
    EXPECT_EQ(resp.info().name(), c.map.name());
    EXPECT_GT(resp.info().raster_width(), 0u);
    EXPECT_GT(resp.info().raster_height(), 0u);
    EXPECT_GT(resp.info().bytes_held(), 0u);
    EXPECT_TRUE(resp.info().cached());
    ids.insert(resp.map_id());
  }
  EXPECT_EQ(ids.size(), cases.size());
}

TEST_F(ServerRpcTest, SameMapTwiceAndAcrossFormatsGivesOneId) {
  v1::RegisterMapResponse first, second, text, json;
  ASSERT_TRUE(Register(*stub_, GridMap(), &first).ok());
  ASSERT_TRUE(Register(*stub_, GridMap(), &second).ok());
  EXPECT_EQ(first.map_id(), second.map_id());
  EXPECT_FALSE(first.already_registered());
  EXPECT_TRUE(second.already_registered());
  // The MovingAI text of the same grid is the same map.
  ASSERT_TRUE(Register(*stub_, MovingAiMap(), &text).ok());
  EXPECT_EQ(text.map_id(), first.map_id());
  EXPECT_TRUE(text.already_registered());
  // The JSON world file of the rectangle world too.
  const std::string rect = MustRegister(*stub_, RectWorldMap());
  ASSERT_TRUE(Register(*stub_, RectWorldJsonMap(), &json).ok());
  EXPECT_EQ(json.map_id(), rect);
  // Another robot radius is another prepared map, so another id.
  EXPECT_NE(MustRegister(*stub_, RectWorldMap(), 2.0), rect);
}

TEST_F(ServerRpcTest, ConcurrentRegistrationsOfOneMapPrepareOnce) {
  const v1::Map map = testing::RandomRectWorld(40, 11);
  std::vector<std::thread> threads;
  std::vector<v1::RegisterMapResponse> responses(6);
  for (auto& r : responses) {
    threads.emplace_back([&] { EXPECT_TRUE(Register(*stub_, map, &r).ok()); });
  }
  for (auto& t : threads) t.join();
  int fresh = 0;
  for (const auto& r : responses) {
    EXPECT_EQ(r.map_id(), responses[0].map_id());
    fresh += r.already_registered() ? 0 : 1;
  }
  EXPECT_EQ(fresh, 1);
  EXPECT_EQ(server_->registry().Stats().preparations, 1u);
}

TEST_F(ServerRpcTest, PlansAroundTheWall) {
  const std::string id = MustRegister(*stub_, RectWorldMap());
  for (v1::Planner planner : {v1::PLANNER_VISIBILITY, v1::PLANNER_SKELETON, v1::PLANNER_DP,
                              v1::PLANNER_DP_PLUS, v1::PLANNER_UNSPECIFIED}) {
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s =
        stub_->PlanPath(ctx.get(), PlanRequest(id, P(10, 50), P(90, 50), planner), &resp);
    ASSERT_TRUE(s.ok()) << planner << ": " << s.error_message();
    ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << planner << ": " << resp.message();
    const Polyline path = ToPolyline(resp.path());
    ASSERT_GE(path.size(), 3u) << planner;  // The wall is in the way.
    EXPECT_EQ(path.front(), Vec2(10, 50));
    EXPECT_EQ(path.back(), Vec2(90, 50));
    EXPECT_NEAR(resp.length(), PathLength(path), 1e-9);
    // The shortest way passes a corner of the wall: 2 * |(30, 30)| + 20.
    const double optimum = 2 * std::hypot(30.0, 30.0) + 20;
    EXPECT_GE(resp.length(), optimum - 1e-6) << planner;
    if (planner == v1::PLANNER_VISIBILITY) {
      EXPECT_NEAR(resp.length(), optimum, 1e-6);
    }
    EXPECT_GE(resp.queue_us(), 0);
    EXPECT_GT(resp.counters().graph_vertices(), 0u) << planner;
    // And the server agrees the answer is free.
    std::vector<v1::Point> pts(resp.path().begin(), resp.path().end());
    EXPECT_TRUE(Validate(id, pts).valid()) << planner;
  }
}

TEST_F(ServerRpcTest, PlansOnGridsInTheirFrames) {
  const std::string grid = MustRegister(*stub_, GridMap());
  const std::string ros = MustRegister(*stub_, RosMap());
  // Cell (1, 1) to cell (6, 1) across the wall at column 4, rows 0..3.
  struct Case {
    std::string id;
    double ox, oy, res;
  };
  for (const Case& c : {Case{grid, 0, 0, 1}, Case{ros, -1, -2, 0.5}}) {
    auto center = [&](int i, int j) {
      return P(c.ox + (i + 0.5) * c.res, c.oy + (j + 0.5) * c.res);
    };
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    ASSERT_TRUE(
        stub_
            ->PlanPath(ctx.get(),
                       PlanRequest(c.id, center(1, 1), center(6, 1), v1::PLANNER_VISIBILITY), &resp)
            .ok());
    ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
    // The way over the wall's top (y = 4 cells) is longer than 5 cells.
    EXPECT_GT(resp.length(), 5 * c.res + 1e-9);
    std::vector<v1::Point> pts(resp.path().begin(), resp.path().end());
    EXPECT_TRUE(Validate(c.id, pts).valid());
    // Straight through the wall is not.
    const v1::ValidatePathResponse through = Validate(c.id, {center(1, 1), center(6, 1)});
    EXPECT_FALSE(through.valid());
    EXPECT_EQ(through.first_invalid_index(), 0);
  }
}

TEST_F(ServerRpcTest, PlanningOutcomesAreInTheResponse) {
  const std::string id = MustRegister(*stub_, RectWorldMap());
  v1::Map split = RectWorldMap("split");
  // Past the map's edges: a wall ending on the edge leaves the edge itself free.
  split.mutable_rect_world()->mutable_obstacles(0)->set_min_y(-1);
  split.mutable_rect_world()->mutable_obstacles(0)->set_max_y(101);
  const std::string split_id = MustRegister(*stub_, split);
  struct Case {
    std::string id;
    v1::Point start, goal;
    v1::PlanOutcome outcome;
  };
  const std::vector<Case> cases = {
      {id, P(50, 50), P(90, 50), v1::OUTCOME_START_OCCUPIED},
      {id, P(10, 50), P(50, 50), v1::OUTCOME_GOAL_OCCUPIED},
      {id, P(-5, 50), P(90, 50), v1::OUTCOME_START_OUTSIDE_MAP},
      {id, P(10, 50), P(90, 150), v1::OUTCOME_GOAL_OUTSIDE_MAP},
      {split_id, P(10, 50), P(90, 50), v1::OUTCOME_NO_PATH},
  };
  for (const Case& c : cases) {
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub_->PlanPath(ctx.get(), PlanRequest(c.id, c.start, c.goal), &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(resp.outcome(), c.outcome) << resp.message();
    EXPECT_FALSE(resp.message().empty());
    EXPECT_EQ(resp.path_size(), 0);
  }
}

TEST_F(ServerRpcTest, GoalToleranceMovesAnOccupiedGoal) {
  const std::string id = MustRegister(*stub_, RectWorldMap());
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(45, 50));  // 5 inside the wall.
  req.mutable_options()->set_goal_tolerance(8);
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  ASSERT_TRUE(stub_->PlanPath(ctx.get(), req, &resp).ok());
  ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  EXPECT_TRUE(resp.goal_adjusted());
  const Vec2 used(resp.goal_used().x(), resp.goal_used().y());
  EXPECT_LE((used - Vec2(45, 50)).norm(), 8 + 1e-9);
  EXPECT_EQ(ToPolyline(resp.path()).back(), used);
}

TEST_F(ServerRpcTest, BatchReportsOneOutcomePerQuery) {
  const std::string id = MustRegister(*stub_, RectWorldMap());
  v1::PlanPathsRequest req;
  req.set_map_id(id);
  req.mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
  const std::vector<std::pair<v1::Point, v1::Point>> queries = {
      {P(10, 50), P(90, 50)}, {P(50, 50), P(90, 50)}, {P(10, 10), P(90, 90)}};
  for (const auto& [s, g] : queries) {
    v1::PlanQuery* q = req.add_queries();
    *q->mutable_start() = s;
    *q->mutable_goal() = g;
  }
  v1::PlanPathsResponse resp;
  auto ctx = Ctx();
  ASSERT_TRUE(stub_->PlanPaths(ctx.get(), req, &resp).ok());
  ASSERT_EQ(resp.results_size(), 3);
  EXPECT_EQ(resp.results(0).outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(resp.results(1).outcome(), v1::OUTCOME_START_OCCUPIED);
  EXPECT_EQ(resp.results(2).outcome(), v1::OUTCOME_OK);
  // Each result is what a single PlanPath gives.
  for (int k = 0; k < 3; ++k) {
    v1::PlanPathResponse single;
    auto c = Ctx();
    ASSERT_TRUE(
        stub_->PlanPath(c.get(), PlanRequest(id, queries[k].first, queries[k].second), &single)
            .ok());
    EXPECT_EQ(single.outcome(), resp.results(k).outcome());
    EXPECT_DOUBLE_EQ(single.length(), resp.results(k).length());
  }
  // An empty batch is a valid, empty answer.
  req.clear_queries();
  auto c2 = Ctx();
  ASSERT_TRUE(stub_->PlanPaths(c2.get(), req, &resp).ok());
  EXPECT_EQ(resp.results_size(), 0);
}

TEST_F(ServerRpcTest, ValidatesPathsAndNamesTheFirstFault) {
  const std::string id = MustRegister(*stub_, RectWorldMap());
  v1::ValidatePathResponse ok = Validate(id, {P(10, 50), P(40, 85), P(60, 85), P(90, 50)});
  EXPECT_TRUE(ok.valid());
  EXPECT_EQ(ok.first_invalid_index(), -1);
  EXPECT_NEAR(ok.length(), 2 * std::hypot(30.0, 35.0) + 20, 1e-9);
  // Touching the wall's corner is allowed (closed obstacles, open interiors).
  EXPECT_TRUE(Validate(id, {P(10, 50), P(40, 80), P(60, 80), P(90, 50)}).valid());
  // The second segment cuts the wall.
  v1::ValidatePathResponse cut = Validate(id, {P(10, 50), P(30, 50), P(70, 50)});
  EXPECT_FALSE(cut.valid());
  EXPECT_EQ(cut.first_invalid_index(), 1);
  EXPECT_TRUE(absl::StrContains(cut.message(), "segment 1")) << cut.message();
  // A point outside the map.
  v1::ValidatePathResponse out = Validate(id, {P(10, 50), P(10, 90), P(10, 120)});
  EXPECT_FALSE(out.valid());
  EXPECT_EQ(out.first_invalid_index(), 2);
  EXPECT_TRUE(absl::StrContains(out.message(), "outside")) << out.message();
  // A free path for a point robot is not free for a wide one.
  EXPECT_TRUE(Validate(id, {P(10, 82), P(90, 82)}).valid());
  EXPECT_FALSE(Validate(id, {P(10, 82), P(90, 82)}, 5.0).valid());
}

TEST_F(ServerRpcTest, PlansForAnotherRobotRadiusAndCachesTheVariant) {
  const std::string id = MustRegister(*stub_, RectWorldMap());
  EXPECT_EQ(server_->registry().Stats().prepared_maps, 1u);
  const uint64_t misses = server_->registry().Stats().misses;
  // Eight concurrent first requests for radius 4: one preparation.
  std::vector<std::thread> threads;
  std::vector<v1::PlanPathResponse> responses(8);
  for (auto& r : responses) {
    threads.emplace_back([&] {
      v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50));
      req.mutable_options()->set_robot_radius(4);
      auto ctx = Ctx();
      EXPECT_TRUE(stub_->PlanPath(ctx.get(), req, &r).ok());
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(server_->registry().Stats().misses, misses + 1);
  EXPECT_EQ(server_->registry().Stats().prepared_maps, 2u);
  for (const auto& r : responses) {
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.message();
    EXPECT_DOUBLE_EQ(r.length(), responses[0].length());
    std::vector<v1::Point> pts(r.path().begin(), r.path().end());
    EXPECT_TRUE(Validate(id, pts, 4.0).valid());
  }
  // Wider robot, longer way round.
  v1::PlanPathResponse thin;
  auto ctx = Ctx();
  ASSERT_TRUE(stub_->PlanPath(ctx.get(), PlanRequest(id, P(10, 50), P(90, 50)), &thin).ok());
  EXPECT_GT(responses[0].length(), thin.length());
}

TEST_F(ServerRpcTest, GetListDelete) {
  const std::string a = MustRegister(*stub_, RectWorldMap());
  const std::string b = MustRegister(*stub_, GridMap());
  v1::GetMapRequest get;
  get.set_map_id(a);
  v1::GetMapResponse info;
  auto c1 = Ctx();
  ASSERT_TRUE(stub_->GetMap(c1.get(), get, &info).ok());
  EXPECT_EQ(info.info().name(), "wall");
  EXPECT_EQ(info.info().kind(), "rect_world");
  EXPECT_DOUBLE_EQ(info.info().max_x(), 100);
  EXPECT_DOUBLE_EQ(info.info().max_y(), 100);

  v1::ListMapsResponse list;
  auto c2 = Ctx();
  ASSERT_TRUE(stub_->ListMaps(c2.get(), {}, &list).ok());
  std::set<std::string> listed;
  for (const auto& m : list.maps()) listed.insert(m.map_id());
  EXPECT_EQ(listed, (std::set<std::string>{a, b}));

  v1::DeleteMapRequest del;
  del.set_map_id(a);
  v1::DeleteMapResponse unused;
  auto c3 = Ctx();
  ASSERT_TRUE(stub_->DeleteMap(c3.get(), del, &unused).ok());
  auto c4 = Ctx();
  EXPECT_EQ(stub_->DeleteMap(c4.get(), del, &unused).error_code(), grpc::StatusCode::NOT_FOUND);
  auto c5 = Ctx();
  EXPECT_EQ(stub_->GetMap(c5.get(), get, &info).error_code(), grpc::StatusCode::NOT_FOUND);
  v1::PlanPathResponse plan;
  auto c6 = Ctx();
  EXPECT_EQ(stub_->PlanPath(c6.get(), PlanRequest(a, P(10, 50), P(90, 50)), &plan).error_code(),
            grpc::StatusCode::NOT_FOUND);
  auto c7 = Ctx();
  ASSERT_TRUE(stub_->ListMaps(c7.get(), {}, &list).ok());
  ASSERT_EQ(list.maps_size(), 1);
  EXPECT_EQ(list.maps(0).map_id(), b);
  EXPECT_EQ(server_->registry().Stats().prepared_maps, 1u);
}

TEST_F(ServerRpcTest, PingEchoesDirectlyAndThroughThePool) {
  for (bool via_pool : {false, true}) {
    v1::PingRequest req;
    req.set_payload("hello");
    req.set_via_pool(via_pool);
    v1::PingResponse resp;
    auto ctx = Ctx();
    ASSERT_TRUE(stub_->Ping(ctx.get(), req, &resp).ok());
    EXPECT_EQ(resp.payload(), "hello");
    EXPECT_TRUE(absl::StrContains(resp.server_id(), absl::StrCat(":", server_->port(), "/")))
        << resp.server_id();
  }
}

TEST_F(ServerRpcTest, ReflectionListsTheServices) {
  // grpc.reflection.v1alpha by hand (its generated code ships inside
  // libgrpc++_reflection only): ServerReflectionRequest{list_services = ""}
  // is field 7, an empty string: bytes 0x3a 0x00.
  grpc::GenericStub generic(Channel(server_->address()));
  grpc::CompletionQueue cq;
  auto ctx = Ctx(absl::Seconds(10));
  auto call = generic.PrepareCall(
      ctx.get(), "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* tag = nullptr;
  bool ok = false;
  auto step = [&] { return cq.Next(&tag, &ok) && ok; };
  call->StartCall(reinterpret_cast<void*>(1));
  ASSERT_TRUE(step());
  const char request[] = {0x3a, 0x00};
  grpc::Slice slice(request, sizeof request);
  grpc::ByteBuffer out(&slice, 1);
  call->Write(out, reinterpret_cast<void*>(2));
  ASSERT_TRUE(step());
  grpc::ByteBuffer in;
  call->Read(&in, reinterpret_cast<void*>(3));
  ASSERT_TRUE(step());
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(in.Dump(&slices).ok());
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  EXPECT_TRUE(absl::StrContains(bytes, "dpnav.v1.PathPlanner"));
  EXPECT_TRUE(absl::StrContains(bytes, "grpc.health.v1.Health"));
  call->WritesDone(reinterpret_cast<void*>(4));
  step();
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  step();
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
}

// ------------------------------------------------------ malformed requests

struct Malformed {
  std::string what;
  std::function<grpc::Status(v1::PathPlanner::Stub&, const std::string& id)> call;
  grpc::StatusCode code;
};

void PrintTo(const Malformed& c, std::ostream* os) { *os << c.what; }

grpc::Status Plan(v1::PathPlanner::Stub& stub, v1::PlanPathRequest req) {
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  return stub.PlanPath(ctx.get(), req, &resp);
}

grpc::Status PlanWith(v1::PathPlanner::Stub& stub, const std::string& id,
                      const std::function<void(v1::PlanPathRequest*)>& mutate) {
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  mutate(&req);
  return Plan(stub, req);
}

grpc::Status Batch(v1::PathPlanner::Stub& stub, const std::string& id, int n,
                   const std::function<void(v1::PlanPathsRequest*)>& mutate = {}) {
  v1::PlanPathsRequest req;
  req.set_map_id(id);
  for (int k = 0; k < n; ++k) {
    *req.add_queries()->mutable_start() = P(10, 50);
    *req.mutable_queries(k)->mutable_goal() = P(90, 50);
  }
  if (mutate) mutate(&req);
  v1::PlanPathsResponse resp;
  auto ctx = Ctx();
  return stub.PlanPaths(ctx.get(), req, &resp);
}

grpc::Status ValidateCall(v1::PathPlanner::Stub& stub, const std::string& id,
                          std::vector<v1::Point> pts, std::optional<double> radius = {}) {
  v1::ValidatePathRequest req;
  req.set_map_id(id);
  for (const auto& p : pts) *req.add_path() = p;
  if (radius) req.set_robot_radius(*radius);
  v1::ValidatePathResponse resp;
  auto ctx = Ctx();
  return stub.ValidatePath(ctx.get(), req, &resp);
}

grpc::Status RegisterWith(v1::PathPlanner::Stub& stub, v1::Map map,
                          const std::function<void(v1::RegisterMapRequest*)>& mutate = {}) {
  v1::RegisterMapRequest req;
  *req.mutable_map() = std::move(map);
  if (mutate) mutate(&req);
  v1::RegisterMapResponse resp;
  auto ctx = Ctx();
  return stub.RegisterMap(ctx.get(), req, &resp);
}

const char kUnknownMapId[] = "m_0123456789abcdef0123456789abcdef";
const double kNan = std::nan("");
const double kInf = INFINITY;

// The rows: each a call against a server with a batch limit of 10, a path
// limit of 100 points and 256 KiB messages (given the id of its one good
// map), and the status code it must get.
const std::vector<Malformed>& MalformedCases() {
  static const auto* const cases = new std::vector<Malformed>{
      // PlanPath.
      {"empty map id", [](auto& s, auto&) { return PlanWith(s, "", [](auto*) {}); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"malformed map id",
       [](auto& s, auto&) { return PlanWith(s, "../../etc/passwd", [](auto*) {}); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"unknown map id", [&](auto& s, auto&) { return PlanWith(s, kUnknownMapId, [](auto*) {}); },
       grpc::StatusCode::NOT_FOUND},
      {"NaN start x",
       [&](auto& s, auto& m) {
         return PlanWith(s, m, [&](auto* r) { r->mutable_start()->set_x(kNan); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"infinite goal y",
       [&](auto& s, auto& m) {
         return PlanWith(s, m, [&](auto* r) { r->mutable_goal()->set_y(kInf); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"unknown planner",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) {
           r->mutable_options()->set_planner(static_cast<v1::Planner>(99));
         });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"W = 10^6",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) { r->mutable_options()->set_window(1000000); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"W = 10^6 with the visibility planner",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) {
           r->mutable_options()->set_window(1000000);
           r->mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
         });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"iterations = 10^6",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) { r->mutable_options()->set_max_iterations(1000000); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN cell size",
       [&](auto& s, auto& m) {
         return PlanWith(s, m, [&](auto* r) { r->mutable_options()->set_cell_size(kNan); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"cell size larger than the map",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) { r->mutable_options()->set_cell_size(1e9); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"negative goal tolerance",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) { r->mutable_options()->set_goal_tolerance(-1); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"negative robot radius",
       [](auto& s, auto& m) {
         return PlanWith(s, m, [](auto* r) { r->mutable_options()->set_robot_radius(-1); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN robot radius",
       [&](auto& s, auto& m) {
         return PlanWith(s, m, [&](auto* r) { r->mutable_options()->set_robot_radius(kNan); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      // PlanPaths.
      {"batch over --max-batch", [](auto& s, auto& m) { return Batch(s, m, 11); },
       grpc::StatusCode::RESOURCE_EXHAUSTED},
      // (A NaN in one query is that item's OUTCOME_INVALID_ARGUMENT: see
      // server_contract_test's BatchItemsHaveTheirOwnOutcomes.)
      {"batch on an unknown map", [&](auto& s, auto&) { return Batch(s, kUnknownMapId, 2); },
       grpc::StatusCode::NOT_FOUND},
      {"batch with an empty map id", [](auto& s, auto&) { return Batch(s, "", 2); },
       grpc::StatusCode::INVALID_ARGUMENT},
      // ValidatePath.
      {"empty path", [](auto& s, auto& m) { return ValidateCall(s, m, {}); },
       grpc::StatusCode::INVALID_ARGUMENT},
      // (A one-point path is valid input: see server_contract_test's
      // StartEqualsGoalPlansAPathThatValidates.)
      {"NaN path point",
       [&](auto& s, auto& m) {
         return ValidateCall(s, m, {P(10, 10), P(kNan, 3)});
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"path on an unknown map",
       [&](auto& s, auto&) {
         return ValidateCall(s, kUnknownMapId, {P(1, 1), P(2, 2)});
       },
       grpc::StatusCode::NOT_FOUND},
      {"path with a negative radius",
       [](auto& s, auto& m) {
         return ValidateCall(s, m, {P(1, 1), P(2, 2)}, -2.0);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"path over --max-path-points",
       [](auto& s, auto& m) { return ValidateCall(s, m, std::vector<v1::Point>(101, P(1, 1))); },
       grpc::StatusCode::RESOURCE_EXHAUSTED},
      // RegisterMap.
      {"no map", [](auto& s, auto&) { return RegisterWith(s, v1::Map()); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN width",
       [&](auto& s, auto&) {
         v1::Map m = RectWorldMap();
         m.mutable_rect_world()->set_width(kNan);
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"zero height",
       [](auto& s, auto&) {
         v1::Map m = RectWorldMap();
         m.mutable_rect_world()->set_height(0);
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"negative grid resolution",
       [](auto& s, auto&) {
         v1::Map m = GridMap();
         m.mutable_grid()->set_resolution(-1);
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"10^9 x 10^9 grid",
       [](auto& s, auto&) {
         v1::Map m = GridMap();
         m.mutable_grid()->set_width(1000000000);
         m.mutable_grid()->set_height(1000000000);
         return RegisterWith(s, m);
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED},
      {"grid cells not width x height",
       [](auto& s, auto&) {
         v1::Map m = GridMap();
         m.mutable_grid()->set_cells("abc");
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"truncated PGM",
       [](auto& s, auto&) {
         v1::Map m = RosMap();
         m.mutable_encoded()->set_image(m.encoded().image().substr(0, 30));
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"YAML without image",
       [](auto& s, auto&) {
         v1::Map m = RosMap();
         m.mutable_encoded()->set_data("resolution: 0.5\norigin: [0, 0, 0]\n");
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"MovingAI with a short row",
       [](auto& s, auto&) {
         v1::Map m = MovingAiMap();
         m.mutable_encoded()->set_data("type octile\nheight 2\nwidth 3\nmap\n...\n..\n");
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"encoded format unspecified",
       [](auto& s, auto&) {
         v1::Map m = MovingAiMap();
         m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_UNSPECIFIED);
         return RegisterWith(s, m);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN preparation radius",
       [&](auto& s, auto&) {
         return RegisterWith(s, RectWorldMap(),
                             [&](auto* r) { r->mutable_options()->set_robot_radius(kNan); });
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"message over --max-message-bytes",
       [](auto& s, auto&) { return RegisterWith(s, testing::RandomRectWorld(20000, 1)); },
       grpc::StatusCode::RESOURCE_EXHAUSTED},
      // GetMap / DeleteMap.
      {"get with an empty id",
       [](auto& s, auto&) {
         v1::GetMapResponse r;
         auto ctx = Ctx();
         return s.GetMap(ctx.get(), v1::GetMapRequest(), &r);
       },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"get an unknown id",
       [&](auto& s, auto&) {
         v1::GetMapRequest q;
         q.set_map_id(kUnknownMapId);
         v1::GetMapResponse r;
         auto ctx = Ctx();
         return s.GetMap(ctx.get(), q, &r);
       },
       grpc::StatusCode::NOT_FOUND},
      {"delete an unknown id",
       [&](auto& s, auto&) {
         v1::DeleteMapRequest q;
         q.set_map_id(kUnknownMapId);
         v1::DeleteMapResponse r;
         auto ctx = Ctx();
         return s.DeleteMap(ctx.get(), q, &r);
       },
       grpc::StatusCode::NOT_FOUND},
  };
  return *cases;
}

class ServerMalformedRequests : public ::testing::TestWithParam<Malformed> {
 protected:
  void SetUp() override {
    ServerOptions o = TestOptions();
    o.max_batch = 10;
    o.max_path_points = 100;
    o.max_message_bytes = 256 << 10;
    server_ = StartServer(o);
    stub_ = Stub(server_->address());
    id_ = MustRegister(*stub_, RectWorldMap());
  }

  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
  std::string id_;
};

TEST_P(ServerMalformedRequests, GetsItsDocumentedCodeAndAMessage) {
  const Malformed& c = GetParam();
  const grpc::Status s = c.call(*stub_, id_);
  EXPECT_EQ(s.error_code(), c.code) << c.what << ": " << s.error_message();
  EXPECT_FALSE(s.error_message().empty()) << c.what;
  // It did not hurt the server: the good map still plans.
  EXPECT_TRUE(PlanWith(*stub_, id_, [](auto*) {}).ok());
}

INSTANTIATE_TEST_SUITE_P(Rows, ServerMalformedRequests, ::testing::ValuesIn(MalformedCases()),
                         [](const ::testing::TestParamInfo<Malformed>& info) {
                           return ::dpnav::testing::ParamTestName(info.param.what);
                         });

TEST(ServerBearerToken, GuardsMutatingCallsOnly) {
  ServerOptions o = TestOptions();
  o.auth_token = "s3cret-token";
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::RegisterMapResponse resp;
  EXPECT_EQ(Register(*stub, RectWorldMap(), &resp).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Register(*stub, RectWorldMap(), &resp, 0, "wrong").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  ASSERT_TRUE(Register(*stub, RectWorldMap(), &resp, 0, "s3cret-token").ok());
  // Planning and reading need no token.
  v1::PlanPathResponse plan;
  auto c1 = Ctx();
  EXPECT_TRUE(
      stub->PlanPath(c1.get(), PlanRequest(resp.map_id(), P(10, 50), P(90, 50)), &plan).ok());
  v1::ListMapsResponse list;
  auto c2 = Ctx();
  EXPECT_TRUE(stub->ListMaps(c2.get(), {}, &list).ok());
  // Deleting does.
  v1::DeleteMapRequest del;
  del.set_map_id(resp.map_id());
  v1::DeleteMapResponse unused;
  auto c3 = Ctx();
  EXPECT_EQ(stub->DeleteMap(c3.get(), del, &unused).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  auto c4 = Ctx();
  c4->AddMetadata("authorization", "Bearer s3cret-token");
  EXPECT_TRUE(stub->DeleteMap(c4.get(), del, &unused).ok());
}

TEST(ServerRecorder, AppendsEveryPlanningRequestWithItsArrival) {
  const std::string dir = TempDir("record");
  ServerOptions o = TestOptions();
  o.record_path = dir + "/requests.bin";
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  const int64_t before = absl::ToUnixNanos(absl::Now());
  for (int k = 0; k < 3; ++k) {
    v1::PlanPathResponse r;
    auto ctx = Ctx();
    ASSERT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 10 + k), P(90, 50)), &r).ok());
  }
  ASSERT_TRUE(Batch(*stub, id, 2).ok());
  // Refused requests are recorded too (replays reproduce the load).
  ASSERT_FALSE(PlanWith(*stub, "", [](auto*) {}).ok());
  server->Shutdown();
  const int64_t after = absl::ToUnixNanos(absl::Now());

  const std::string bytes = ReadFile(o.record_path);
  google::protobuf::io::ArrayInputStream raw(bytes.data(), static_cast<int>(bytes.size()));
  google::protobuf::io::CodedInputStream in(&raw);
  std::vector<v1::RecordedRequest> records;
  uint32_t size = 0;
  while (in.ReadVarint32(&size)) {
    const auto limit = in.PushLimit(static_cast<int>(size));
    v1::RecordedRequest r;
    ASSERT_TRUE(r.ParseFromCodedStream(&in));
    in.PopLimit(limit);
    records.push_back(r);
  }
  ASSERT_EQ(records.size(), 5u);
  int64_t last = before;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(records[k].has_plan_path());
    EXPECT_EQ(records[k].plan_path().map_id(), id);
    EXPECT_DOUBLE_EQ(records[k].plan_path().start().y(), 10 + k);
  }
  ASSERT_TRUE(records[3].has_plan_paths());
  EXPECT_EQ(records[3].plan_paths().queries_size(), 2);
  EXPECT_EQ(records[4].plan_path().map_id(), "");
  for (const auto& r : records) {
    EXPECT_GE(r.arrival_unix_nanos(), last);
    EXPECT_LE(r.arrival_unix_nanos(), after);
    last = r.arrival_unix_nanos();
  }
}

TEST(ServerCache, EvictsLeastRecentlyUsedAndPreparesAgainOnDemand) {
  ServerOptions o = TestOptions();
  o.cache_bytes = 1;  // Room for one prepared map at a time.
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  const std::string a = MustRegister(*stub, RectWorldMap());
  const std::string b = MustRegister(*stub, GridMap());
  RegistryStats stats = server->registry().Stats();
  EXPECT_EQ(stats.prepared_maps, 1u);
  EXPECT_GE(stats.evictions, 1u);
  v1::GetMapRequest get;
  get.set_map_id(a);
  v1::GetMapResponse info;
  auto c1 = Ctx();
  ASSERT_TRUE(stub->GetMap(c1.get(), get, &info).ok());
  EXPECT_FALSE(info.info().cached());
  EXPECT_GT(info.info().skeleton_vertices() + info.info().raster_width(), 0u);
  // Planning on the evicted map prepares it again.
  v1::PlanPathResponse plan;
  auto c2 = Ctx();
  ASSERT_TRUE(stub->PlanPath(c2.get(), PlanRequest(a, P(10, 50), P(90, 50)), &plan).ok());
  EXPECT_EQ(plan.outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(server->registry().Stats().misses, stats.misses + 1);
  EXPECT_LE(server->registry().Stats().prepared_maps, 1u);
}

}  // namespace
}  // namespace dpnav::server
