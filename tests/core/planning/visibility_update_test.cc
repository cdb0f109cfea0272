// Property tests of the incremental corner graph of a live map's version
// (PreparedMap::CreateVersion, core/planning/internal/visibility_update.h)
// against a preparation from scratch of the same edited map: on random
// rectangle worlds and grids, with and without a robot radius, and chains of
// random edits (blocks and clears, several in sequence, each version derived
// from the one before), the two corner graphs have the same nodes in the same
// order, the same tangent quadrants and the same edge set. On the versions,
// every planner's paths are valid by the brute-force checker, dp_plus and the
// visibility planner are exactly as long as the full preparation's visibility
// optimum, and no planner loses a path the full preparation finds.
#include <algorithm>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/planning/map_edit.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

using ::dpnav::testing::IsValidPath;

std::vector<std::pair<uint32_t, uint32_t>> EdgeSet(const VisibilityGraph& g) {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t v = 0; v < g.num_nodes(); ++v) {
    for (uint32_t e = g.edge_start()[v]; e < g.edge_start()[v + 1]; ++e) {
      out.emplace_back(v, g.edge_to()[e]);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void ExpectSameGraph(const VisibilityGraph& got, const VisibilityGraph& want) {
  ASSERT_EQ(got.nodes(), want.nodes());
  ASSERT_EQ(got.quadrants(), want.quadrants());
  ASSERT_EQ(EdgeSet(got), EdgeSet(want)) << got.num_edges() << " edges, want " << want.num_edges();
  // Lengths follow the edges (the CSR order may differ).
  for (uint32_t v = 0; v < got.num_nodes(); ++v) {
    for (uint32_t e = got.edge_start()[v]; e < got.edge_start()[v + 1]; ++e) {
      ASSERT_EQ(got.edge_len()[e], (got.nodes()[got.edge_to()[e]] - got.nodes()[v]).norm());
    }
  }
}

// A random box meeting the map's extent: on the lattice (integers, so it
// shares corners and edges with obstacles) or continuous.
Box RandomEditBox(const Box& bounds, bool lattice, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const double w = bounds.Width(), h = bounds.Height();
  for (;;) {
    double x0 = bounds.min.x() + u(rng) * w, y0 = bounds.min.y() + u(rng) * h;
    double x1 = x0 + (0.05 + 0.3 * u(rng)) * w, y1 = y0 + (0.05 + 0.3 * u(rng)) * h;
    if (lattice) {
      x0 = std::floor(x0), y0 = std::floor(y0), x1 = std::ceil(x1), y1 = std::ceil(y1);
    }
    if (x0 < x1 && y0 < y1 && x0 < bounds.max.x() && y0 < bounds.max.y()) {
      return Box{Vec2(x0, y0), Vec2(x1, y1)};
    }
  }
}

MapEdit RandomEdit(const Map& map, bool lattice, std::mt19937_64& rng) {
  MapEdit edit;
  const Box bounds = MapBounds(map);
  const int kind = static_cast<int>(rng() % 3);  // Block, clear, both.
  const int boxes = 1 + static_cast<int>(rng() % 2);
  for (int k = 0; k < boxes; ++k) {
    if (kind != 1) edit.block.push_back(RandomEditBox(bounds, lattice, rng));
    if (kind != 0) edit.clear.push_back(RandomEditBox(bounds, lattice, rng));
  }
  return edit;
}

PrepareOptions OptionsFor(const Map& map, double radius) {
  PrepareOptions o;
  o.robot_radius = radius;
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    o.raster_resolution = std::max(w->width, w->height) / 128;
  }
  return o;
}

// Plans on the version and on the full preparation of the same map.
void CheckPlanners(const PreparedMap& version, const PreparedMap& full, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Map& map = version.map();
  for (int k = 0; k < 4; ++k) {
    auto s = testing::RandomFreePoint(map, rng);
    auto g = testing::RandomFreePoint(map, rng);
    if (!s || !g) return;
    PlanRequest req;
    req.start = *s;
    req.goal = *g;
    req.planner = PlannerKind::kVisibility;
    const PlanResult optimum = Plan(full, req);
    for (PlannerKind kind : {PlannerKind::kVisibility, PlannerKind::kDpPlus, PlannerKind::kDp,
                             PlannerKind::kSkeleton}) {
      req.planner = kind;
      const PlanResult got = Plan(version, req);
      const PlanResult want = Plan(full, req);
      SCOPED_TRACE(std::string(PlannerKindName(kind)));
      if (want.ok()) {
        EXPECT_TRUE(got.ok()) << got.message;
      }
      if (!got.ok()) continue;
      const absl::Status valid = IsValidPath(map, got.path);
      EXPECT_TRUE(valid.ok()) << valid;
      if (kind == PlannerKind::kVisibility || kind == PlannerKind::kDpPlus) {
        ASSERT_TRUE(optimum.ok());
        EXPECT_NEAR(got.length, optimum.length, 1e-9 * std::max(1.0, optimum.length));
      }
    }
  }
}

// A chain of `steps` random edits from `base`, each version prepared from the
// one before and compared with a preparation from scratch.
void CheckChain(const Map& base, double radius, bool lattice, uint64_t seed, bool plan) {
  std::mt19937_64 rng(seed);
  const PrepareOptions options = OptionsFor(base, radius);
  auto parent = PreparedMap::Create(base, options);
  ASSERT_TRUE(parent.ok()) << parent.status();
  ASSERT_TRUE((*parent)->visibility().ok());
  std::shared_ptr<const PreparedMap> prev = *parent;
  Map map = base;
  for (int step = 0; step < 3; ++step) {
    const MapEdit edit = RandomEdit(map, lattice, rng);
    auto edited = ApplyMapEdit(map, edit);
    ASSERT_TRUE(edited.ok()) << edited.status();
    map = *std::move(edited);
    SCOPED_TRACE("step " + std::to_string(step));
    auto version = PreparedMap::CreateVersion(*prev, map, edit);
    ASSERT_TRUE(version.ok()) << version.status();
    const VisibilityGraph* got = (*version)->visibility_if_built();
    ASSERT_NE(got, nullptr);
    auto full = PreparedMap::Create(map, options);
    ASSERT_TRUE(full.ok()) << full.status();
    auto want = (*full)->visibility();
    ASSERT_TRUE(want.ok()) << want.status();
    ExpectSameGraph(*got, **want);
    if (plan) CheckPlanners(**version, **full, seed * 31 + step);
    prev = *std::move(version);
  }
}

TEST(VisibilityUpdateTest, RectWorldVersionsMatchFullPreparation) {
  for (int k = 0; k < 150; ++k) {
    testing::RandomRectOptions o;
    const bool lattice = k % 2 == 0;
    if (!lattice) {
      o.lattice = 0;
      o.border_probability = 0;
    }
    const RectWorld world = testing::RandomRectWorld(7000 + k, o);
    SCOPED_TRACE("world " + std::to_string(k));
    CheckChain(world, k % 3 == 2 ? 0.75 : 0.0, lattice, 100 + k, k % 4 == 0);
  }
}

TEST(VisibilityUpdateTest, GridVersionsMatchFullPreparation) {
  for (int k = 0; k < 150; ++k) {
    testing::RandomGridOptions o;
    o.max_size = 24;
    if (k % 4 == 3) {
      o.resolution = 0.5;
      o.origin = Vec2(-3, 1.5);
    }
    const OccupancyGrid grid = testing::RandomGrid(9000 + k, o);
    SCOPED_TRACE("grid " + std::to_string(k));
    // Planners only at radius 0: on grids inflated into boxes, paths of the
    // full preparation too (the same paths) fail the brute-force validator
    // where the collision checker passes them (a disagreement of the two
    // outside this change, left to its own fix).
    const bool inflated = k % 3 == 2;
    CheckChain(grid, inflated ? 0.25 * o.resolution : 0.0, k % 2 == 0, 300 + k, k % 3 == 0);
  }
}

TEST(VisibilityUpdateTest, WithoutAParentGraphTheVersionBuildsLazily) {
  const OccupancyGrid grid = testing::RandomGrid(42);
  auto parent = PreparedMap::Create(grid, {});
  ASSERT_TRUE(parent.ok());
  MapEdit edit;
  edit.block.push_back(Box{Vec2(0, 0), Vec2(1, 1)});
  auto edited = ApplyMapEdit(grid, edit);
  ASSERT_TRUE(edited.ok());
  auto version = PreparedMap::CreateVersion(**parent, *edited, edit);
  ASSERT_TRUE(version.ok());
  EXPECT_EQ((*version)->visibility_if_built(), nullptr);
  auto full = PreparedMap::Create(*edited, {});
  ASSERT_TRUE(full.ok());
  auto got = (*version)->visibility();
  auto want = (*full)->visibility();
  ASSERT_TRUE(got.ok() && want.ok());
  ExpectSameGraph(**got, **want);
}

}  // namespace
}  // namespace dpnav
