// Live maps over loopback gRPC (in-process servers): UpdateMap makes an
// immutable version whose id is the content hash registration uses, that
// plans around the blocked boxes (paths checked by the brute-force
// validator on the edited map written out by hand) while the parent still
// plans as before; versions survive a restart and are seen by a replica
// sharing the store; a version with a time to live expires (WatchMap events,
// NOT_FOUND, the store file removed); bad input gets the right codes with
// escaped messages.
#include <filesystem>

#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

v1::Rectangle R(double x0, double y0, double x1, double y1) {
  v1::Rectangle r;
  r.set_min_x(x0);
  r.set_min_y(y0);
  r.set_max_x(x1);
  r.set_max_y(y1);
  return r;
}

grpc::Status Update(v1::PathPlanner::Stub& stub, const std::string& id,
                    const std::vector<v1::Rectangle>& block,
                    const std::vector<v1::Rectangle>& clear, v1::UpdateMapResponse* response,
                    double ttl = 0) {
  v1::UpdateMapRequest req;
  req.set_map_id(id);
  for (const auto& b : block) *req.add_block() = b;
  for (const auto& c : clear) *req.add_clear() = c;
  req.set_ttl_seconds(ttl);
  auto ctx = Ctx(absl::Seconds(60));
  return stub.UpdateMap(ctx.get(), req, response);
}

// The wall world (x 40..60, y 20..80 in 100 x 100) with extra obstacles, as
// core sees it: the oracle's map.
RectWorld WallWorldWith(const std::vector<Box>& extra) {
  RectWorld w;
  w.width = w.height = 100;
  w.obstacles.push_back(Box{Vec2(40, 20), Vec2(60, 80)});
  for (const Box& b : extra) w.obstacles.push_back(b);
  return w;
}

Polyline PathOf(const v1::PlanPathResponse& r) {
  Polyline path;
  for (const v1::Point& p : r.path()) path.emplace_back(p.x(), p.y());
  return path;
}

v1::PlanPathResponse MustPlan(v1::PathPlanner::Stub& stub, const std::string& id,
                              v1::Planner planner = v1::PLANNER_DP_PLUS) {
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s =
      stub.PlanPath(ctx.get(), PlanRequest(id, P(20, 50), P(80, 50), planner), &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return resp;
}

ServerOptions StoreOptions(const std::string& dir) {
  ServerOptions o = TestOptions();
  o.map_store = dir;
  o.watch_poll_interval = absl::Milliseconds(20);
  return o;
}

TEST(LiveMapsTest, UpdateBlocksAPassageAndTheParentStillPlans) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string base = MustRegister(*stub, RectWorldMap());
  v1::UpdateMapResponse up;
  ASSERT_TRUE(Update(*stub, base, {R(40, 0, 60, 20)}, {}, &up).ok());
  const std::string v1_id = up.map_id();
  EXPECT_NE(v1_id, base);
  EXPECT_FALSE(up.already_registered());
  EXPECT_EQ(up.info().parent_id(), base);
  EXPECT_EQ(up.info().base_id(), base);
  EXPECT_EQ(up.info().version(), 1u);
  ASSERT_EQ(up.info().blocked_size(), 1);
  EXPECT_EQ(up.info().blocked(0).max_y(), 20);
  EXPECT_EQ(up.info().expires_unix_ms(), 0);

  const RectWorld edited = WallWorldWith({Box{Vec2(40, 0), Vec2(60, 20)}});
  for (v1::Planner planner :
       {v1::PLANNER_DP_PLUS, v1::PLANNER_VISIBILITY, v1::PLANNER_SKELETON, v1::PLANNER_DP}) {
    const v1::PlanPathResponse on_version = MustPlan(*stub, v1_id, planner);
    ASSERT_EQ(on_version.outcome(), v1::OUTCOME_OK) << planner;
    EXPECT_TRUE(dpnav::testing::IsValidPath(edited, PathOf(on_version)).ok()) << planner;
    // Over the top: the path reaches y >= 80.
    double top = 0;
    for (const v1::Point& p : on_version.path()) top = std::max(top, p.y());
    EXPECT_GE(top, 80 - 1e-9) << planner;
  }
  // The exact optimum over the top: (20,50)->(40,80)->(60,80)->(80,50).
  const double optimum = 2 * std::hypot(20.0, 30.0) + 20;
  EXPECT_NEAR(MustPlan(*stub, v1_id, v1::PLANNER_VISIBILITY).length(), optimum, 1e-6);
  EXPECT_NEAR(MustPlan(*stub, v1_id).length(), optimum, 1e-6);
  // The parent is unchanged: both passages, the same optimum by symmetry,
  // and a path through the bottom is still valid there.
  const v1::PlanPathResponse on_base = MustPlan(*stub, base, v1::PLANNER_VISIBILITY);
  ASSERT_EQ(on_base.outcome(), v1::OUTCOME_OK);
  EXPECT_TRUE(dpnav::testing::IsValidPath(WallWorldWith({}), PathOf(on_base)).ok());

  // Blocking the other passage too leaves no path; the first version still plans.
  v1::UpdateMapResponse up2;
  ASSERT_TRUE(Update(*stub, v1_id, {R(40, 80, 60, 100)}, {}, &up2).ok());
  EXPECT_EQ(up2.info().version(), 2u);
  EXPECT_EQ(up2.info().parent_id(), v1_id);
  EXPECT_EQ(up2.info().base_id(), base);
  EXPECT_EQ(MustPlan(*stub, up2.map_id()).outcome(), v1::OUTCOME_NO_PATH);
  EXPECT_EQ(MustPlan(*stub, v1_id).outcome(), v1::OUTCOME_OK);

  // ValidatePath against each version: the bottom path breaks on version 1.
  v1::ValidatePathRequest vreq;
  vreq.set_map_id(v1_id);
  for (const v1::Point& p : on_base.path()) *vreq.add_path() = p;
  bool bottom = false;
  for (const v1::Point& p : on_base.path()) bottom = bottom || p.y() <= 20 + 1e-9;
  if (bottom) {
    v1::ValidatePathResponse vresp;
    auto ctx = Ctx();
    ASSERT_TRUE(stub->ValidatePath(ctx.get(), vreq, &vresp).ok());
    EXPECT_FALSE(vresp.valid());
  }
}

TEST(LiveMapsTest, VersionIdsAreContentHashes) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string base = MustRegister(*stub, RectWorldMap());
  v1::UpdateMapResponse up;
  ASSERT_TRUE(Update(*stub, base, {R(40, 0, 60, 20)}, {}, &up).ok());
  // The edited map registered directly has the version's id.
  v1::Map direct = RectWorldMap();
  *direct.mutable_rect_world()->add_obstacles() = R(40, 0, 60, 20);
  v1::RegisterMapResponse reg;
  ASSERT_TRUE(Register(*stub, direct, &reg).ok());
  EXPECT_EQ(reg.map_id(), up.map_id());
  EXPECT_TRUE(reg.already_registered());
  // Clearing the block gives the base back: its id, nothing new.
  v1::UpdateMapResponse back;
  ASSERT_TRUE(Update(*stub, up.map_id(), {}, {R(40, 0, 60, 20)}, &back).ok());
  EXPECT_EQ(back.map_id(), base);
  EXPECT_TRUE(back.already_registered());
  // Clearing the wall wholly is the empty world.
  v1::UpdateMapResponse cleared;
  ASSERT_TRUE(Update(*stub, base, {}, {R(30, 10, 70, 90)}, &cleared).ok());
  v1::Map empty = RectWorldMap();
  empty.mutable_rect_world()->clear_obstacles();
  v1::RegisterMapResponse empty_reg;
  ASSERT_TRUE(Register(*stub, empty, &empty_reg).ok());
  EXPECT_EQ(empty_reg.map_id(), cleared.map_id());
  EXPECT_NEAR(MustPlan(*stub, cleared.map_id()).length(), 60, 1e-6);
}

TEST(LiveMapsTest, GridBoxesStandForTheCellsTheyOverlap) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string base = MustRegister(*stub, GridMap());
  v1::UpdateMapResponse up;
  // Opens the wall's cells (4, 0..3) and blocks (1..2, 2..3) by a box
  // reaching half into the cells.
  ASSERT_TRUE(Update(*stub, base, {R(1.5, 2.5, 2.5, 3.5)}, {R(4, 0, 5, 4)}, &up).ok());
  v1::Map direct = GridMap();
  std::string cells = direct.grid().cells();
  for (int j = 0; j < 4; ++j) cells[j * kGridW + 4] = 0;
  for (int j = 2; j <= 3; ++j) {
    for (int i = 1; i <= 2; ++i) cells[j * kGridW + i] = 1;
  }
  direct.mutable_grid()->set_cells(cells);
  v1::RegisterMapResponse reg;
  ASSERT_TRUE(Register(*stub, direct, &reg).ok());
  EXPECT_EQ(reg.map_id(), up.map_id());
}

TEST(LiveMapsTest, VersionsSurviveARestartAndReachReplicas) {
  const std::string dir = TempDir("live_restart");
  std::string base, version;
  {
    auto a = StartServer(StoreOptions(dir));
    auto b = StartServer(StoreOptions(dir));
    auto stub_a = Stub(a->address());
    auto stub_b = Stub(b->address());
    base = MustRegister(*stub_a, RectWorldMap());
    // B watches the base; A makes the version; B hears of it through the store.
    auto wctx = Ctx(absl::Seconds(20));
    v1::WatchMapRequest wreq;
    wreq.set_map_id(base);
    auto reader = stub_b->WatchMap(wctx.get(), wreq);
    v1::WatchMapEvent event;
    ASSERT_TRUE(reader->Read(&event));
    EXPECT_EQ(event.kind(), v1::WatchMapEvent::KIND_WATCHING);
    v1::UpdateMapResponse up;
    ASSERT_TRUE(Update(*stub_a, base, {R(40, 0, 60, 20)}, {}, &up).ok());
    version = up.map_id();
    ASSERT_TRUE(std::filesystem::exists(dir + "/" + version + ".dpmap"));
    ASSERT_TRUE(reader->Read(&event));
    EXPECT_EQ(event.kind(), v1::WatchMapEvent::KIND_NEW_VERSION);
    EXPECT_EQ(event.map_id(), version);
    EXPECT_EQ(event.watched_id(), base);
    EXPECT_EQ(event.info().parent_id(), base);
    EXPECT_EQ(event.info().version(), 1u);
    wctx->TryCancel();
    // B plans on the version A made.
    const v1::PlanPathResponse on_b = MustPlan(*stub_b, version, v1::PLANNER_VISIBILITY);
    EXPECT_NEAR(on_b.length(), 2 * std::hypot(20.0, 30.0) + 20, 1e-6);
  }
  auto restarted = StartServer(StoreOptions(dir));
  auto stub = Stub(restarted->address());
  v1::GetMapRequest get;
  get.set_map_id(version);
  v1::GetMapResponse info;
  auto ctx = Ctx();
  ASSERT_TRUE(stub->GetMap(ctx.get(), get, &info).ok());
  EXPECT_EQ(info.info().parent_id(), base);
  EXPECT_EQ(info.info().version(), 1u);
  ASSERT_EQ(info.info().blocked_size(), 1);
  EXPECT_EQ(MustPlan(*stub, version).outcome(), v1::OUTCOME_OK);
}

TEST(LiveMapsTest, AVersionWithATimeToLiveExpires) {
  const std::string dir = TempDir("live_ttl");
  auto server = StartServer(StoreOptions(dir));
  auto stub = Stub(server->address());
  const std::string base = MustRegister(*stub, RectWorldMap());
  auto wctx = Ctx(absl::Seconds(20));
  v1::WatchMapRequest wreq;
  wreq.set_map_id(base);
  auto reader = stub->WatchMap(wctx.get(), wreq);
  v1::WatchMapEvent event;
  ASSERT_TRUE(reader->Read(&event));
  ASSERT_EQ(event.kind(), v1::WatchMapEvent::KIND_WATCHING);
  v1::UpdateMapResponse up;
  const int64_t before = absl::ToUnixMillis(absl::Now());
  ASSERT_TRUE(Update(*stub, base, {R(40, 0, 60, 20)}, {}, &up, /*ttl=*/1.0).ok());
  EXPECT_GE(up.info().expires_unix_ms(), before + 1000);
  // The time to live counts from the request, so a slow preparation (a
  // sanitizer build) may spend all of it; while it lasts, the version plans.
  if (absl::ToUnixMillis(absl::Now()) + 500 < up.info().expires_unix_ms()) {
    EXPECT_EQ(MustPlan(*stub, up.map_id()).outcome(), v1::OUTCOME_OK);
  }
  ASSERT_TRUE(reader->Read(&event));
  EXPECT_EQ(event.kind(), v1::WatchMapEvent::KIND_NEW_VERSION);
  // The expiry reaches the watcher (the server's poll finds it due).
  ASSERT_TRUE(reader->Read(&event));
  EXPECT_EQ(event.kind(), v1::WatchMapEvent::KIND_EXPIRED);
  EXPECT_EQ(event.map_id(), up.map_id());
  EXPECT_GE(absl::ToUnixMillis(absl::Now()), up.info().expires_unix_ms());
  wctx->TryCancel();
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s =
      stub->PlanPath(ctx.get(), PlanRequest(up.map_id(), P(20, 50), P(80, 50)), &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND) << s.error_message();
  EXPECT_FALSE(std::filesystem::exists(dir + "/" + up.map_id() + ".dpmap"));
  EXPECT_EQ(MustPlan(*stub, base).outcome(), v1::OUTCOME_OK);
}

TEST(LiveMapsTest, BadUpdatesGetClearCodes) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string base = MustRegister(*stub, RectWorldMap());
  v1::UpdateMapResponse up;
  const std::string unknown = "m_0123456789abcdef0123456789abcdef";
  EXPECT_EQ(Update(*stub, unknown, {R(1, 1, 2, 2)}, {}, &up).error_code(),
            grpc::StatusCode::NOT_FOUND);
  const double nan = std::nan("");
  EXPECT_EQ(Update(*stub, base, {R(nan, 1, 2, 2)}, {}, &up).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Update(*stub, base, {}, {R(1, 1, 1, 2)}, &up).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Update(*stub, base, {R(200, 200, 300, 300)}, {}, &up).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Update(*stub, base, {}, {}, &up).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Update(*stub, base, {R(1, 1, 2, 2)}, {}, &up, -1).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Update(*stub, base, {R(1, 1, 2, 2)}, {}, &up, nan).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  std::vector<v1::Rectangle> many(1001, R(1, 1, 2, 2));
  EXPECT_EQ(Update(*stub, base, many, {}, &up).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  many.resize(1000);
  EXPECT_TRUE(Update(*stub, base, many, {}, &up).ok());
  const grpc::Status bad_id = Update(*stub, "m_\n\x01zz", {R(1, 1, 2, 2)}, {}, &up);
  EXPECT_EQ(bad_id.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  for (char c : bad_id.error_message()) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << int(c);
  // WatchMap of a malformed id fails at once.
  auto wctx = Ctx(absl::Seconds(5));
  v1::WatchMapRequest wreq;
  wreq.set_map_id("nope\n");
  auto reader = stub->WatchMap(wctx.get(), wreq);
  v1::WatchMapEvent event;
  EXPECT_FALSE(reader->Read(&event));
  const grpc::Status ws = reader->Finish();
  EXPECT_EQ(ws.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  for (char c : ws.error_message()) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << int(c);
}

}  // namespace
}  // namespace dpnav::server
