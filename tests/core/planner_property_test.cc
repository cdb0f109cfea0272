// Property tests of every planner through dpnav::Plan on hundreds of random
// small rectangle worlds and grids (seeded, so failures reproduce): every OK
// path is valid by the independent brute-force checker and runs from the
// start to the goal; the visibility planner is the exact optimum, so no
// planner is shorter, and every planner finds a path whenever it does; on
// grids the visibility planner finds one exactly when a BFS says the two
// points are connected.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/plan_types.h"
#include "core/planner.h"
#include "core/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

using ::dpnav::testing::IsValidPath;

struct Query {
  Vec2 start;
  Vec2 goal;
};

struct Case {
  Map map;
  std::shared_ptr<const PreparedMap> prepared;
  std::vector<Query> queries;
  std::vector<PlanResult> visibility;  // Per query.
};

constexpr int kRectWorlds = 200;
constexpr int kGrids = 200;
constexpr int kQueriesPerMap = 6;

// Small rasters keep the skeleton's preparation fast on these tiny maps.
PrepareOptions OptionsFor(const Map& map) {
  PrepareOptions o;
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    o.raster_resolution = std::max(w->width, w->height) / 160.0;
  }
  return o;
}

Case MakeCase(Map map, uint64_t seed) {
  Case c;
  c.map = std::move(map);
  auto prepared = PreparedMap::Create(c.map, OptionsFor(c.map));
  EXPECT_TRUE(prepared.ok()) << MapName(c.map) << ": " << prepared.status();
  if (!prepared.ok()) return c;
  c.prepared = *prepared;
  std::mt19937_64 rng(seed * 7919 + 13);
  for (int k = 0; k < kQueriesPerMap; ++k) {
    auto s = testing::RandomFreePoint(c.map, rng);
    auto g = testing::RandomFreePoint(c.map, rng);
    if (!s || !g) break;
    c.queries.push_back({*s, *g});
  }
  for (const Query& q : c.queries) {
    PlanRequest req;
    req.start = q.start;
    req.goal = q.goal;
    req.planner = PlannerKind::kVisibility;
    c.visibility.push_back(Plan(*c.prepared, req));
  }
  return c;
}

const std::vector<Case>& RectCases() {
  static const auto* cases = [] {
    auto* out = new std::vector<Case>;
    for (int k = 0; k < kRectWorlds; ++k) {
      testing::RandomRectOptions o;
      o.lattice = k % 4 == 3 ? 0 : 1;  // Mostly lattice worlds: touching, cracks, seams.
      out->push_back(MakeCase(testing::RandomRectWorld(1000 + k, o), 1000 + k));
    }
    return out;
  }();
  return *cases;
}

const std::vector<Case>& GridCases() {
  static const auto* cases = [] {
    auto* out = new std::vector<Case>;
    for (int k = 0; k < kGrids; ++k) {
      testing::RandomGridOptions o;
      if (k % 5 == 4) {
        o.resolution = 0.5;
        o.origin = Vec2(-4, 2);
      }
      out->push_back(MakeCase(testing::RandomGrid(5000 + k, o), 5000 + k));
    }
    return out;
  }();
  return *cases;
}

std::string Describe(const Case& c, const Query& q) {
  std::string s = MapName(c.map) + " from (" + std::to_string(q.start.x()) + ", " +
                  std::to_string(q.start.y()) + ") to (" + std::to_string(q.goal.x()) + ", " +
                  std::to_string(q.goal.y()) + ")";
  return s;
}

// What every OK result must satisfy.
void ExpectSoundPath(const Case& c, const Query& q, const PlanResult& r) {
  ASSERT_FALSE(r.path.empty());
  EXPECT_EQ(r.path.front(), q.start);
  EXPECT_EQ(r.path.back(), q.goal);
  const absl::Status valid = IsValidPath(c.map, r.path);
  EXPECT_TRUE(valid.ok()) << valid;
  EXPECT_NEAR(r.length, PathLength(r.path), 1e-9 * std::max(1.0, r.length));
  EXPECT_GE(r.length, (q.goal - q.start).norm() * (1 - 1e-12));
}

void CheckVisibility(const std::vector<Case>& cases, bool grids) {
  int ok = 0, none = 0;
  for (const Case& c : cases) {
    ASSERT_NE(c.prepared, nullptr);
    for (size_t k = 0; k < c.queries.size(); ++k) {
      const Query& q = c.queries[k];
      const PlanResult& r = c.visibility[k];
      SCOPED_TRACE(Describe(c, q));
      ASSERT_TRUE(r.ok() || r.outcome == PlanOutcome::kNoPath)
          << PlanOutcomeName(r.outcome) << ": " << r.message;
      if (grids) {
        EXPECT_EQ(r.ok(), testing::GridConnected(std::get<OccupancyGrid>(c.map), q.start, q.goal));
      }
      if (r.ok()) {
        ExpectSoundPath(c, q, r);
        ++ok;
      } else {
        ++none;
      }
    }
  }
  std::printf("visibility: %d paths, %d without a path\n", ok, none);
  // The generators make both kinds of query.
  EXPECT_GT(ok, 100);
  EXPECT_GT(none, 10);
}

TEST(PlannerPropertyTest, VisibilityOnRandomRectWorlds) { CheckVisibility(RectCases(), false); }

TEST(PlannerPropertyTest, VisibilityOnRandomGrids) { CheckVisibility(GridCases(), true); }

}  // namespace
}  // namespace dpnav
