// Unit tests of the server's parts that need no network: status mapping, map
// codec and ids, the store's file format, the worker pool, flags' byte sizes,
// metrics rendering.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "absl/synchronization/notification.h"
#include "gtest/gtest.h"
#include "server/byte_size.h"
#include "server/map_codec.h"
#include "server/map_registry.h"
#include "server/map_store.h"
#include "server/metrics.h"
#include "server/status_mapping.h"
#include "server/worker_pool.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using testing::GridMap;
using testing::MovingAiMap;
using testing::RectWorldJsonMap;
using testing::RectWorldMap;
using testing::RosMap;

CanonicalMap MustDecode(const v1::Map& map, double radius = 0, double raster = 0) {
  v1::PrepareOptions o;
  o.set_robot_radius(radius);
  o.set_raster_resolution(raster);
  auto decoded = DecodeRegistration(map, o, MapLimits{});
  EXPECT_TRUE(decoded.ok()) << decoded.status();
  return decoded.ok() ? *decoded : CanonicalMap{};
}

TEST(StatusMapping, PlanningOutcomesAreOkOnTheWire) {
  for (PlanOutcome o :
       {PlanOutcome::kOk, PlanOutcome::kNoPath, PlanOutcome::kStartOccupied,
        PlanOutcome::kGoalOccupied, PlanOutcome::kStartOutsideMap, PlanOutcome::kGoalOutsideMap}) {
    EXPECT_TRUE(OutcomeRpcStatus(o, "x").ok()) << PlanOutcomeName(o);
    EXPECT_FALSE(OutcomeIsRpcError(o));
    EXPECT_EQ(ProtoOutcomeName(ToProtoOutcome(o)), PlanOutcomeName(o));
  }
  EXPECT_EQ(OutcomeRpcStatus(PlanOutcome::kDeadlineExceeded, "late").error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(OutcomeRpcStatus(PlanOutcome::kCancelled, "c").error_code(),
            grpc::StatusCode::CANCELLED);
  EXPECT_EQ(OutcomeRpcStatus(PlanOutcome::kInvalidArgument, "bad").error_message(), "bad");
  EXPECT_EQ(ToProtoOutcome(PlanOutcome::kInvalidArgument), v1::OUTCOME_INVALID_ARGUMENT);
}

TEST(StatusMapping, AbslCodesKeepCodeAndMessage) {
  const grpc::Status s = ToGrpcStatus(absl::NotFoundError("no map m_1"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "no map m_1");
  EXPECT_EQ(ToGrpcStatus(absl::ResourceExhaustedError("x")).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(ToGrpcStatus(absl::UnauthenticatedError("x")).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::RESOURCE_EXHAUSTED), "RESOURCE_EXHAUSTED");
}

TEST(MapCodec, IdIsStableAndWellFormed) {
  const CanonicalMap a = MustDecode(RectWorldMap());
  const CanonicalMap b = MustDecode(RectWorldMap());
  EXPECT_EQ(a.id, b.id);
  EXPECT_TRUE(IsWellFormedMapId(a.id)) << a.id;
  EXPECT_FALSE(IsWellFormedMapId("m_xyz"));
  EXPECT_FALSE(IsWellFormedMapId("../../etc/passwd"));
}

TEST(MapCodec, IdIgnoresObstacleOrderDuplicatesAndName) {
  v1::Map m = testing::RandomRectWorld(20, 7);
  const std::string id = MustDecode(m).id;
  v1::Map shuffled = m;
  auto* obs = shuffled.mutable_rect_world()->mutable_obstacles();
  std::reverse(obs->begin(), obs->end());
  *shuffled.mutable_rect_world()->add_obstacles() = m.rect_world().obstacles(3);  // Duplicate.
  shuffled.set_name("another name");
  EXPECT_EQ(MustDecode(shuffled).id, id);
}

TEST(MapCodec, IdDependsOnContentAndPreparation) {
  const std::string base = MustDecode(RectWorldMap()).id;
  v1::Map moved = RectWorldMap();
  moved.mutable_rect_world()->mutable_obstacles(0)->set_max_x(61);
  EXPECT_NE(MustDecode(moved).id, base);
  EXPECT_NE(MustDecode(RectWorldMap(), 1.0).id, base);
  EXPECT_NE(MustDecode(RectWorldMap(), 0, 0.5).id, base);
  // Grids ignore the raster resolution, so it does not split their ids.
  EXPECT_EQ(MustDecode(GridMap(), 0, 0.5).id, MustDecode(GridMap()).id);
}

TEST(MapCodec, SameMapInDifferentFormatsHasOneId) {
  EXPECT_EQ(MustDecode(RectWorldJsonMap()).id, MustDecode(RectWorldMap()).id);
  EXPECT_EQ(MustDecode(MovingAiMap()).id, MustDecode(GridMap()).id);
  // A grid whose cells hold 7 instead of 1 is the same map.
  v1::Map sevens = GridMap();
  std::string cells = sevens.grid().cells();
  for (char& c : cells) c = c ? 7 : 0;
  sevens.mutable_grid()->set_cells(cells);
  EXPECT_EQ(MustDecode(sevens).id, MustDecode(GridMap()).id);
}

TEST(MapCodec, MovingAiMatchesTheGridRowForRow) {
  // MovingAI row j is grid row j (y down = world y), so the text of the test
  // grid decodes to the raw grid cell for cell.
  const CanonicalMap text = MustDecode(MovingAiMap());
  const CanonicalMap raw = MustDecode(GridMap());
  const auto& a = std::get<OccupancyGrid>(*text.map);
  const auto& b = std::get<OccupancyGrid>(*raw.map);
  EXPECT_EQ(a.blocked, b.blocked);
  EXPECT_EQ(text.id, raw.id);
}

TEST(MapCodec, RosMapUsesYamlFrame) {
  const CanonicalMap ros = MustDecode(RosMap());
  const auto& g = std::get<OccupancyGrid>(*ros.map);
  EXPECT_EQ(g.width, testing::kGridW);
  EXPECT_EQ(g.height, testing::kGridH);
  EXPECT_DOUBLE_EQ(g.resolution, 0.5);
  EXPECT_DOUBLE_EQ(g.origin.x(), -1.0);
  EXPECT_DOUBLE_EQ(g.origin.y(), -2.0);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) EXPECT_EQ(g.Blocked(i, j), testing::GridBlocked(i, j));
  }
}

TEST(MapCodec, CanonicalBytesRoundTrip) {
  for (const v1::Map& m : {RectWorldMap(), GridMap(), testing::RandomRectWorld(30, 3)}) {
    const CanonicalMap c = MustDecode(m);
    auto back = DecodeCanonicalMap(c.canonical_bytes, MapName(*c.map));
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(EncodeCanonicalMap(*back), c.canonical_bytes);
    EXPECT_EQ(ComputeMapId(EncodeCanonicalMap(*back), c.options), c.id);
  }
  EXPECT_FALSE(DecodeCanonicalMap("DPNAVCM1\x01", "x").ok());
  EXPECT_FALSE(DecodeCanonicalMap("", "x").ok());
}

struct BadMap {
  const char* what;
  std::function<void(v1::Map*, v1::PrepareOptions*)> mutate;
  absl::StatusCode code;
};

TEST(MapCodec, MalformedMapsGetTheirCodes) {
  const double nan = std::nan("");
  const std::vector<BadMap> cases = {
      {"no kind", [](v1::Map* m, v1::PrepareOptions*) { m->clear_kind(); },
       absl::StatusCode::kInvalidArgument},
      {"NaN width",
       [=](v1::Map* m, v1::PrepareOptions*) { m->mutable_rect_world()->set_width(nan); },
       absl::StatusCode::kInvalidArgument},
      {"zero height",
       [](v1::Map* m, v1::PrepareOptions*) { m->mutable_rect_world()->set_height(0); },
       absl::StatusCode::kInvalidArgument},
      {"negative width",
       [](v1::Map* m, v1::PrepareOptions*) { m->mutable_rect_world()->set_width(-5); },
       absl::StatusCode::kInvalidArgument},
      {"infinite obstacle",
       [](v1::Map* m, v1::PrepareOptions*) {
         m->mutable_rect_world()->mutable_obstacles(0)->set_max_x(INFINITY);
       },
       absl::StatusCode::kInvalidArgument},
      {"obstacle min > max",
       [](v1::Map* m, v1::PrepareOptions*) {
         m->mutable_rect_world()->mutable_obstacles(0)->set_min_x(70);
       },
       absl::StatusCode::kInvalidArgument},
      {"NaN radius", [=](v1::Map*, v1::PrepareOptions* o) { o->set_robot_radius(nan); },
       absl::StatusCode::kInvalidArgument},
      {"negative radius", [](v1::Map*, v1::PrepareOptions* o) { o->set_robot_radius(-1); },
       absl::StatusCode::kInvalidArgument},
      {"negative raster", [](v1::Map*, v1::PrepareOptions* o) { o->set_raster_resolution(-1); },
       absl::StatusCode::kInvalidArgument},
      {"raster over the cell limit",
       [](v1::Map*, v1::PrepareOptions* o) { o->set_raster_resolution(1e-4); },
       absl::StatusCode::kResourceExhausted},
  };
  for (const BadMap& c : cases) {
    v1::Map m = RectWorldMap();
    v1::PrepareOptions o;
    c.mutate(&m, &o);
    auto r = DecodeRegistration(m, o, MapLimits{});
    EXPECT_EQ(r.status().code(), c.code) << c.what << ": " << r.status();
    EXPECT_FALSE(r.status().message().empty()) << c.what;
  }
  const std::vector<BadMap> grids = {
      {"zero width", [](v1::Map* m, v1::PrepareOptions*) { m->mutable_grid()->set_width(0); },
       absl::StatusCode::kInvalidArgument},
      {"cells short", [](v1::Map* m, v1::PrepareOptions*) { m->mutable_grid()->set_cells("ab"); },
       absl::StatusCode::kInvalidArgument},
      {"1e9 x 1e9",
       [](v1::Map* m, v1::PrepareOptions*) {
         m->mutable_grid()->set_width(1000000000);
         m->mutable_grid()->set_height(1000000000);
       },
       absl::StatusCode::kResourceExhausted},
      {"zero resolution",
       [](v1::Map* m, v1::PrepareOptions*) { m->mutable_grid()->set_resolution(0); },
       absl::StatusCode::kInvalidArgument},
      {"NaN origin",
       [=](v1::Map* m, v1::PrepareOptions*) { m->mutable_grid()->mutable_origin()->set_x(nan); },
       absl::StatusCode::kInvalidArgument},
  };
  for (const BadMap& c : grids) {
    v1::Map m = GridMap();
    v1::PrepareOptions o;
    c.mutate(&m, &o);
    auto r = DecodeRegistration(m, o, MapLimits{});
    EXPECT_EQ(r.status().code(), c.code) << c.what << ": " << r.status();
  }
  // Encoded: unknown format, empty data, truncated PGM, missing image key.
  v1::Map e = RosMap();
  e.mutable_encoded()->set_format(static_cast<v1::EncodedMap::Format>(42));
  EXPECT_EQ(DecodeRegistration(e, {}, {}).status().code(), absl::StatusCode::kInvalidArgument);
  e = MovingAiMap();
  e.mutable_encoded()->clear_data();
  EXPECT_EQ(DecodeRegistration(e, {}, {}).status().code(), absl::StatusCode::kInvalidArgument);
  e = RosMap();
  e.mutable_encoded()->set_image(e.encoded().image().substr(0, 20));
  EXPECT_EQ(DecodeRegistration(e, {}, {}).status().code(), absl::StatusCode::kInvalidArgument);
  e = RosMap();
  e.mutable_encoded()->set_data("resolution: 0.5\norigin: [0, 0, 0]\n");
  EXPECT_EQ(DecodeRegistration(e, {}, {}).status().code(), absl::StatusCode::kInvalidArgument);
  // The server's own cell limit is tighter than core's.
  EXPECT_EQ(DecodeRegistration(GridMap(), {}, MapLimits{10}).status().code(),
            absl::StatusCode::kResourceExhausted);
}

StoredMap Stored(const v1::Map& m) {
  const CanonicalMap c = MustDecode(m);
  StoredMap s;
  s.id = c.id;
  s.options = c.options;
  s.map = c.map;
  s.stats.raster_width = 12;
  s.stats.skeleton_vertices = 5;
  s.registered_unix_ms = 1234;
  return s;
}

// dp_plus refines with the map's visibility graph; the registry builds it with
// the preparation, so the first PlanPath does not pay for it and the cache
// counts its bytes.
TEST(MapRegistry, PreparesTheRefinementGraphWithTheMap) {
  MapRegistry registry(MapRegistry::Options{});
  const CanonicalMap map = MustDecode(RectWorldMap());
  auto registration = registry.Register(map);
  ASSERT_TRUE(registration.ok()) << registration.status();
  auto prepared = registry.Acquire(map.id, std::nullopt);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  // Checked before anything here asks for the graph (that would build it).
  ASSERT_TRUE((*prepared)->visibility_built());
  EXPECT_GE(registry.Stats().cache_bytes,
            (*prepared)->stats().bytes_held + (*prepared)->visibility_if_built()->BytesHeld());
  EXPECT_NE((*prepared)->refinement_visibility().value_or(nullptr), nullptr);
}

TEST(MapStore, WritesReadsListsAndRemoves) {
  const std::string dir = testing::TempDir("store");
  auto store = MapStore::Open(dir + "/sub");
  ASSERT_TRUE(store.ok()) << store.status();
  const StoredMap a = Stored(RectWorldMap());
  const StoredMap b = Stored(GridMap());
  ASSERT_TRUE((*store)->Put(a).ok());
  ASSERT_TRUE((*store)->Put(b).ok());
  ASSERT_TRUE((*store)->Put(a).ok());  // Replacing is fine.
  std::vector<std::string> ids = {a.id, b.id};
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ((*store)->ListIds(), ids);
  auto back = (*store)->Get(a.id);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->id, a.id);
  EXPECT_EQ(MapName(*back->map), "wall");
  EXPECT_EQ(back->stats.raster_width, 12);
  EXPECT_EQ(back->stats.skeleton_vertices, 5u);
  EXPECT_EQ(back->registered_unix_ms, 1234);
  EXPECT_EQ(EncodeCanonicalMap(*back->map), EncodeCanonicalMap(*a.map));
  EXPECT_TRUE((*store)->Remove(a.id).ok());
  EXPECT_TRUE(absl::IsNotFound((*store)->Remove(a.id)));
  EXPECT_TRUE(absl::IsNotFound((*store)->Get(a.id).status()));
  EXPECT_FALSE((*store)->Contains(a.id));
  // No temporary files are left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir + "/sub")) {
    EXPECT_EQ(e.path().extension(), ".dpmap") << e.path();
  }
}

TEST(MapStore, DetectsTornAndCorruptFiles) {
  const std::string dir = testing::TempDir("store_corrupt");
  auto store = MapStore::Open(dir);
  ASSERT_TRUE(store.ok());
  const StoredMap a = Stored(testing::RandomRectWorld(50, 1));
  const std::string bytes = MapStore::EncodeFile(a);
  ASSERT_TRUE(MapStore::DecodeFile(bytes).ok());
  // Every truncation is detected.
  for (size_t n : {size_t{0}, size_t{7}, size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_EQ(MapStore::DecodeFile(bytes.substr(0, n)).status().code(), absl::StatusCode::kDataLoss)
        << n;
  }
  // So is every single flipped byte (sampled).
  for (size_t k = 0; k < bytes.size(); k += 97) {
    std::string bad = bytes;
    bad[k] ^= 0x20;
    EXPECT_EQ(MapStore::DecodeFile(bad).status().code(), absl::StatusCode::kDataLoss) << k;
  }
  // A valid file under another map's name is refused too.
  const StoredMap b = Stored(GridMap());
  std::ofstream((*store)->PathOf(b.id), std::ios::binary) << bytes;
  EXPECT_EQ((*store)->Get(b.id).status().code(), absl::StatusCode::kDataLoss);
}

TEST(WorkerPool, RefusesWhenFullAndRunsEverythingAccepted) {
  WorkerPool pool("test", 1, 2);
  absl::Notification release, started;
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.Submit({absl::InfiniteFuture(),
                           [&] {
                             started.Notify();
                             release.WaitForNotification();
                             ++ran;
                           },
                           nullptr})
                  .ok());
  started.WaitForNotification();
  EXPECT_TRUE(pool.Submit({absl::InfiniteFuture(), [&] { ++ran; }, nullptr}).ok());
  EXPECT_TRUE(pool.Submit({absl::InfiniteFuture(), [&] { ++ran; }, nullptr}).ok());
  const absl::Status full = pool.Submit({absl::InfiniteFuture(), [&] { ++ran; }, nullptr});
  EXPECT_TRUE(absl::IsResourceExhausted(full)) << full;
  EXPECT_EQ(pool.GetStats().queued, 2u);
  EXPECT_EQ(pool.GetStats().busy, 1);
  EXPECT_EQ(pool.GetStats().rejected, 1u);
  release.Notify();
  pool.Shutdown();
  EXPECT_EQ(ran.load(), 3);
  EXPECT_TRUE(absl::IsUnavailable(pool.Submit({absl::InfiniteFuture(), [] {}, nullptr})));
}

TEST(WorkerPool, ExpiredJobsAreAnsweredNotRun) {
  WorkerPool pool("test", 1, 4);
  absl::Notification release, started;
  std::atomic<int> ran{0}, expired{0};
  ASSERT_TRUE(pool.Submit({absl::InfiniteFuture(),
                           [&] {
                             started.Notify();
                             release.WaitForNotification();
                           },
                           nullptr})
                  .ok());
  started.WaitForNotification();
  ASSERT_TRUE(
      pool.Submit({absl::Now() + absl::Milliseconds(1), [&] { ++ran; }, [&] { ++expired; }}).ok());
  absl::SleepFor(absl::Milliseconds(5));  // Let the queued job's deadline pass.
  release.Notify();
  pool.Shutdown();
  EXPECT_EQ(ran.load(), 0);
  EXPECT_EQ(expired.load(), 1);
  EXPECT_EQ(pool.GetStats().expired, 1u);
}

TEST(ByteSize, ParsesSuffixes) {
  uint64_t b = 0;
  ASSERT_TRUE(ParseByteSize("1048576", &b));
  EXPECT_EQ(b, 1048576u);
  ASSERT_TRUE(ParseByteSize("512Mi", &b));
  EXPECT_EQ(b, 512u << 20);
  ASSERT_TRUE(ParseByteSize("2G", &b));
  EXPECT_EQ(b, 2000000000u);
  EXPECT_FALSE(ParseByteSize("lots", &b));
  EXPECT_FALSE(ParseByteSize("-5", &b));
}

TEST(ServerMetrics, RendersPrometheusText) {
  Metrics m;
  m.RecordRpc("PlanPath", "OK", 0.002);
  m.RecordRpc("PlanPath", "OK", 0.5);
  m.RecordRpc("PlanPath", "NOT_FOUND", 0.0001);
  m.RecordPlan("visibility", "OK", 0.001);
  m.AddCollector([](std::string* out) { AppendGauge(out, "dpnav_test_gauge", "A gauge.", 7); });
  const std::string text = m.Render();
  EXPECT_NE(text.find("dpnav_rpc_requests_total{method=\"PlanPath\",code=\"OK\"} 2\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("dpnav_rpc_requests_total{method=\"PlanPath\",code=\"NOT_FOUND\"} 1\n"),
            std::string::npos);
  EXPECT_NE(text.find("dpnav_rpc_latency_seconds_bucket{method=\"PlanPath\",le=\"0.0025\"} 2\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("dpnav_rpc_latency_seconds_bucket{method=\"PlanPath\",le=\"+Inf\"} 3\n"),
            std::string::npos);
  EXPECT_NE(text.find("dpnav_rpc_latency_seconds_count{method=\"PlanPath\"} 3\n"),
            std::string::npos);
  EXPECT_NE(text.find("dpnav_plans_total{planner=\"visibility\",outcome=\"OK\"} 1\n"),
            std::string::npos);
  EXPECT_NE(text.find("# TYPE dpnav_test_gauge gauge\ndpnav_test_gauge 7\n"), std::string::npos);
  EXPECT_EQ(m.RpcCount("PlanPath", "OK"), 2u);
}

}  // namespace
}  // namespace dpnav::server
