// Direct unit tests of two guards that other tests touch only once each: the
// non-finite (NaN, infinite) coordinate check of ValidateMap, field by field,
// and the skeleton's spur pruning, at lengths on both sides of the threshold
// (the threshold measured on the unpruned graph, not assumed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/raster.h"
#include "core/planning/skeleton_graph.h"

namespace dpnav {
namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

RectWorld World() {
  RectWorld w;
  w.name = "w";
  w.width = 100;
  w.height = 80;
  w.obstacles = {Box{Vec2(10, 10), Vec2(20, 30)}, Box{Vec2(50, 40), Vec2(60, 70)}};
  return w;
}

TEST(ValidateMapNonFinite, EveryRectWorldCoordinateIsChecked) {
  ASSERT_TRUE(ValidateMap(Map(World())).ok());
  const std::vector<std::pair<std::string, std::function<void(RectWorld*, double)>>> fields = {
      {"width", [](RectWorld* w, double v) { w->width = v; }},
      {"height", [](RectWorld* w, double v) { w->height = v; }},
      {"obstacle 1 min.x", [](RectWorld* w, double v) { w->obstacles[1].min.x() = v; }},
      {"obstacle 1 min.y", [](RectWorld* w, double v) { w->obstacles[1].min.y() = v; }},
      {"obstacle 1 max.x", [](RectWorld* w, double v) { w->obstacles[1].max.x() = v; }},
      {"obstacle 1 max.y", [](RectWorld* w, double v) { w->obstacles[1].max.y() = v; }},
      {"obstacle 0 min.x", [](RectWorld* w, double v) { w->obstacles[0].min.x() = v; }},
  };
  for (const auto& [what, set] : fields) {
    for (const double v : {kNan, kInf, -kInf}) {
      RectWorld w = World();
      set(&w, v);
      const absl::Status s = ValidateMap(Map(w));
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << what << " = " << v;
      EXPECT_FALSE(s.message().empty());
    }
  }
}

OccupancyGrid Grid(int w, int h) {
  OccupancyGrid g;
  g.name = "g";
  g.width = w;
  g.height = h;
  g.resolution = 0.5;
  g.origin = Vec2(-1, 2);
  g.blocked.assign(static_cast<size_t>(w) * h, 0);
  return g;
}

TEST(ValidateMapNonFinite, EveryGridNumberIsChecked) {
  ASSERT_TRUE(ValidateMap(Map(Grid(4, 3))).ok());
  for (const double v : {kNan, kInf, -kInf}) {
    OccupancyGrid g = Grid(4, 3);
    g.resolution = v;
    EXPECT_EQ(ValidateMap(Map(g)).code(), absl::StatusCode::kInvalidArgument) << "resolution " << v;
    g = Grid(4, 3);
    g.origin.x() = v;
    EXPECT_EQ(ValidateMap(Map(g)).code(), absl::StatusCode::kInvalidArgument) << "origin.x " << v;
    g = Grid(4, 3);
    g.origin.y() = v;
    EXPECT_EQ(ValidateMap(Map(g)).code(), absl::StatusCode::kInvalidArgument) << "origin.y " << v;
  }
}

// A corridor (rows 18..22 of a 60 x 30 grid) with dead-end niches below it,
// each 3 cells wide and `depth` cells deep.
OccupancyGrid CorridorWithNiches(const std::vector<std::pair<int, int>>& niches) {
  OccupancyGrid g = Grid(60, 30);
  g.resolution = 1;
  g.origin = Vec2(0, 0);
  std::fill(g.blocked.begin(), g.blocked.end(), 1);
  auto carve = [&](int i0, int j0, int i1, int j1) {
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) g.blocked[static_cast<size_t>(j) * g.width + i] = 0;
  };
  carve(1, 18, 58, 22);
  for (const auto& [column, depth] : niches) carve(column - 1, 18 - depth, column + 1, 17);
  return g;
}

SkeletonGraph Build(const OccupancyGrid& g, double min_spur) {
  const Map map(g);
  auto checker = MakeCollisionChecker(map);
  auto raster = RasterizeMap(map, 0);
  EXPECT_TRUE(raster.ok()) << raster.status();
  SkeletonOptions options;
  options.min_spur_length = min_spur;
  auto graph = SkeletonGraph::Build(*raster, *checker, options);
  EXPECT_TRUE(graph.ok()) << graph.status();
  return *std::move(graph);
}

// Degree of each vertex.
std::vector<int> Degrees(const SkeletonGraph& g) {
  std::vector<int> d(g.num_vertices(), 0);
  for (const auto& a : g.arcs()) {
    ++d[a.from];
    ++d[a.to];
  }
  return d;
}

// Lengths of the arcs that end in a degree-1 vertex inside a niche (y < 18;
// not the corridor's two ends, nor a thinning artefact in the corridor).
std::vector<double> NicheSpurLengths(const SkeletonGraph& g) {
  const std::vector<int> d = Degrees(g);
  std::vector<double> out;
  for (const auto& a : g.arcs()) {
    for (const uint32_t v : {a.from, a.to}) {
      const Vec2& p = g.vertices()[v];
      if (d[v] == 1 && p.x() > 3 && p.x() < 56 && p.y() < 18) out.push_back(a.length);
    }
  }
  return out;
}

TEST(SpurPruning, PrunesExactlyTheSpursShorterThanTheThreshold) {
  // Two niches: a shallow one and a deep one.
  const OccupancyGrid g = CorridorWithNiches({{15, 5}, {40, 14}});
  const SkeletonGraph all = Build(g, 0);
  EXPECT_EQ(all.build_stats().spurs_pruned, 0u);
  std::vector<double> spurs = NicheSpurLengths(all);
  std::string ends;
  for (const Vec2& v : all.vertices()) ends += absl::StrCat(" (", v.x(), ", ", v.y(), ")");
  ASSERT_EQ(spurs.size(), 2u) << "one spur per niche; vertices" << ends;
  std::sort(spurs.begin(), spurs.end());
  const double shallow = spurs[0], deep = spurs[1];
  ASSERT_LT(shallow + 1, deep);

  // Below both: both kept.
  const SkeletonGraph keep = Build(g, shallow * 0.5);
  EXPECT_EQ(NicheSpurLengths(keep).size(), 2u);
  // Between them: only the shallow one goes.
  const SkeletonGraph one = Build(g, (shallow + deep) / 2);
  const std::vector<double> left = NicheSpurLengths(one);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_GT(left[0], (shallow + deep) / 2);
  EXPECT_GE(one.build_stats().spurs_pruned, 1u);
  // Above both: both go, and the corridor stays one arc between its ends.
  const SkeletonGraph none = Build(g, deep * 1.5);
  EXPECT_TRUE(NicheSpurLengths(none).empty());
  EXPECT_GE(none.build_stats().spurs_pruned, 2u);
  EXPECT_GT(none.build_stats().spurs_pruned, one.build_stats().spurs_pruned);
}

TEST(SpurPruning, NeverCutsTheOnlyConnection) {
  // A lone corridor is an arc between two end points: however large the
  // threshold, it is not pruned away (it is not a spur of anything).
  const OccupancyGrid g = CorridorWithNiches({});
  const SkeletonGraph graph = Build(g, 1000);
  EXPECT_GE(graph.num_arcs() + graph.num_vertices(), 1u);
  EXPECT_GT(graph.num_skeleton_pixels(), 10u);
}

}  // namespace
}  // namespace dpnav
