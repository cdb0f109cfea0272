// Unit tests of server/map_codec: map ids (stable, independent of obstacle
// order, name and format, dependent on content and preparation), decoding of
// every map format, canonical bytes, and the codes of malformed maps.
#include "server/map_codec.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "gtest/gtest.h"
#include "tests/server/map_codec_test_util.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/param_name.h"

namespace dpnav::server {
namespace {

using testing::GridMap;
using testing::MovingAiMap;
using testing::MustDecode;
using testing::RectWorldJsonMap;
using testing::RectWorldMap;
using testing::RosMap;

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

// A malformed map or preparation: `mutate` applied to a good map (the wall
// world, or the raw grid) must make DecodeRegistration fail with `code`.
struct BadMap {
  const char* what;
  std::function<void(v1::Map*, v1::PrepareOptions*)> mutate;
  absl::StatusCode code;
};

void PrintTo(const BadMap& c, std::ostream* os) { *os << c.what; }

const double kNan = std::nan("");

std::string RowName(const ::testing::TestParamInfo<BadMap>& info) {
  return ::dpnav::testing::ParamTestName(info.param.what);
}

class MalformedRectWorld : public ::testing::TestWithParam<BadMap> {};

TEST_P(MalformedRectWorld, GetsItsCode) {
  const BadMap& c = GetParam();
  v1::Map m = RectWorldMap();
  v1::PrepareOptions o;
  c.mutate(&m, &o);
  auto r = DecodeRegistration(m, o, MapLimits{});
  EXPECT_EQ(r.status().code(), c.code) << c.what << ": " << r.status();
  EXPECT_FALSE(r.status().message().empty()) << c.what;
}

INSTANTIATE_TEST_SUITE_P(
    MapCodec, MalformedRectWorld,
    ::testing::ValuesIn(std::vector<BadMap>{
        {"no kind", [](v1::Map* m, v1::PrepareOptions*) { m->clear_kind(); },
         absl::StatusCode::kInvalidArgument},
        {"NaN width",
         [](v1::Map* m, v1::PrepareOptions*) { m->mutable_rect_world()->set_width(kNan); },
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
        {"NaN radius", [](v1::Map*, v1::PrepareOptions* o) { o->set_robot_radius(kNan); },
         absl::StatusCode::kInvalidArgument},
        {"negative radius", [](v1::Map*, v1::PrepareOptions* o) { o->set_robot_radius(-1); },
         absl::StatusCode::kInvalidArgument},
        {"negative raster", [](v1::Map*, v1::PrepareOptions* o) { o->set_raster_resolution(-1); },
         absl::StatusCode::kInvalidArgument},
        {"raster over the cell limit",
         [](v1::Map*, v1::PrepareOptions* o) { o->set_raster_resolution(1e-4); },
         absl::StatusCode::kResourceExhausted},
    }),
    RowName);

class MalformedGrid : public ::testing::TestWithParam<BadMap> {};

TEST_P(MalformedGrid, GetsItsCode) {
  const BadMap& c = GetParam();
  v1::Map m = GridMap();
  v1::PrepareOptions o;
  c.mutate(&m, &o);
  auto r = DecodeRegistration(m, o, MapLimits{});
  EXPECT_EQ(r.status().code(), c.code) << c.what << ": " << r.status();
}

INSTANTIATE_TEST_SUITE_P(
    MapCodec, MalformedGrid,
    ::testing::ValuesIn(std::vector<BadMap>{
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
         [](v1::Map* m, v1::PrepareOptions*) { m->mutable_grid()->mutable_origin()->set_x(kNan); },
         absl::StatusCode::kInvalidArgument},
    }),
    RowName);

TEST(MapCodec, MalformedEncodedMapsAndLimitsGetTheirCodes) {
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

}  // namespace
}  // namespace dpnav::server
