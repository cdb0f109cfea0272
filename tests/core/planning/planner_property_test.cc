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
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/planning/plan_types.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "core/planning/visibility_graph.h"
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
  // Per query: a path exists with clearance of a few raster cells (rectangle
  // worlds; always true on grids, whose raster is the grid itself).
  std::vector<bool> robust;
};

constexpr int kRectWorlds = 200;
constexpr int kGrids = 200;
constexpr int kQueriesPerMap = 6;
constexpr double kRasterCells = 256;  // Along a rectangle world's longer side.

// Small rasters keep the skeleton's preparation fast on these tiny maps.
PrepareOptions OptionsFor(const Map& map) {
  PrepareOptions o;
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    o.raster_resolution = std::max(w->width, w->height) / kRasterCells;
  }
  return o;
}

// A rectangle world with the boxes grown and the border moved in by
// `clearance`: its free points keep that clearance in the original world.
RectWorld GrownWorld(const RectWorld& w, double clearance) {
  RectWorld grown = w;
  for (Box& b : grown.obstacles) b = b.Grown(clearance);
  const double c = clearance, W = w.width, H = w.height;
  grown.obstacles.push_back(Box{Vec2(-c, -c), Vec2(c, H + c)});
  grown.obstacles.push_back(Box{Vec2(W - c, -c), Vec2(W + c, H + c)});
  grown.obstacles.push_back(Box{Vec2(-c, -c), Vec2(W + c, c)});
  grown.obstacles.push_back(Box{Vec2(-c, H - c), Vec2(W + c, H + c)});
  return grown;
}

// Whether start and goal are joined by a path in `grown` (visibility).
std::vector<bool> RobustQueries(const Map& grown, const std::vector<Query>& queries) {
  auto checker = MakeCollisionChecker(grown);
  auto graph = VisibilityGraph::Build(grown, *checker);
  EXPECT_TRUE(graph.ok()) << graph.status();
  std::vector<bool> out;
  for (const Query& q : queries) {
    Polyline path;
    PlanCounters counters;
    out.push_back(graph.ok() && checker->PointFree(q.start) && checker->PointFree(q.goal) &&
                  graph->ShortestPath(q.start, q.goal, *checker, {}, &path, &counters) ==
                      PlanOutcome::kOk);
  }
  return out;
}

// Queries alternate between any free points (corners, edges, borders
// included) and points with clearance of a few raster cells.
Case MakeCase(Map map, uint64_t seed) {
  Case c;
  c.map = std::move(map);
  auto prepared = PreparedMap::Create(c.map, OptionsFor(c.map));
  EXPECT_TRUE(prepared.ok()) << MapName(c.map) << ": " << prepared.status();
  if (!prepared.ok()) return c;
  c.prepared = *prepared;
  std::optional<Map> grown;
  if (const auto* w = std::get_if<RectWorld>(&c.map)) {
    const PrepareStats& st = c.prepared->stats();
    const double cell = std::max(w->width / st.raster_width, w->height / st.raster_height);
    grown = GrownWorld(*w, 2.5 * cell);
  }
  std::mt19937_64 rng(seed * 7919 + 13);
  auto point = [&](bool clear) {
    if (clear && grown) {
      if (auto p = testing::RandomFreePoint(*grown, rng)) return p;
    }
    return testing::RandomFreePoint(c.map, rng);
  };
  for (int k = 0; k < kQueriesPerMap; ++k) {
    auto s = point(k % 2 == 1);
    auto g = point(k % 2 == 1);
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
  if (grown) {
    c.robust = RobustQueries(*grown, c.queries);
  } else {
    c.robust.assign(c.queries.size(), true);
  }
  return c;
}

const std::vector<Case>& RectCases() {
  static const auto* cases = [] {
    auto* out = new std::vector<Case>;
    for (int k = 0; k < kRectWorlds; ++k) {
      testing::RandomRectOptions o;
      if (k % 2 == 1) {
        // Generic worlds: continuous coordinates, nothing snapped to the border.
        o.lattice = 0;
        o.border_probability = 0;
        o.max_box = 20;
      }  // Else lattice worlds: overlapping boxes, boxes flush with the border.
      // Both kinds draw walls from touching pieces (split boxes, corner contacts).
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

// Every other planner against the visibility optimum: sound paths, never
// shorter, and a path whenever visibility has one (and none when it has none).
//
// Completeness is asserted where a path with clearance exists: the skeleton
// behind skeleton, dp and dp_plus is thinned from a conservative raster, which
// closes passages narrower than a raster cell (the planner's visibility
// fallback finds those). With `strict`, every miss fails.
void CheckPlanner(const std::vector<Case>& cases, PlannerKind kind, bool strict = false) {
  int ok = 0, missed = 0, missed_narrow = 0, narrow = 0;
  double worst_ratio = 1;
  for (const Case& c : cases) {
    ASSERT_NE(c.prepared, nullptr);
    for (size_t k = 0; k < c.queries.size(); ++k) {
      const Query& q = c.queries[k];
      const PlanResult& vis = c.visibility[k];
      SCOPED_TRACE(std::string(PlannerKindName(kind)) + " on " + Describe(c, q));
      PlanRequest req;
      req.start = q.start;
      req.goal = q.goal;
      req.planner = kind;
      const PlanResult r = Plan(*c.prepared, req);
      if (vis.ok() && (strict || c.robust[k])) {
        EXPECT_TRUE(r.ok()) << "visibility found a path of length " << vis.length << "; got "
                            << PlanOutcomeName(r.outcome) << ": " << r.message;
        missed += !r.ok();
      } else if (vis.ok()) {
        ++narrow;
        missed_narrow += !r.ok();
        EXPECT_TRUE(r.ok() || r.outcome == PlanOutcome::kNoPath) << r.message;
      } else {
        EXPECT_EQ(r.outcome, PlanOutcome::kNoPath) << r.message;
      }
      if (!r.ok()) continue;
      ++ok;
      ExpectSoundPath(c, q, r);
      if (vis.ok()) {
        EXPECT_GE(r.length, vis.length * (1 - 1e-9)) << "shorter than the exact optimum";
        if (vis.length > 0) worst_ratio = std::max(worst_ratio, r.length / vis.length);
      }
    }
  }
  std::printf(
      "%s: %d paths, %d missed; only through narrow passages: %d queries, %d missed; "
      "worst length / optimum %.4f\n",
      std::string(PlannerKindName(kind)).c_str(), ok, missed, narrow, missed_narrow, worst_ratio);
}

TEST(PlannerPropertyTest, SkeletonOnRandomRectWorlds) {
  CheckPlanner(RectCases(), PlannerKind::kSkeleton);
}
TEST(PlannerPropertyTest, SkeletonOnRandomGrids) {
  CheckPlanner(GridCases(), PlannerKind::kSkeleton);
}
TEST(PlannerPropertyTest, DpOnRandomRectWorlds) { CheckPlanner(RectCases(), PlannerKind::kDp); }
TEST(PlannerPropertyTest, DpOnRandomGrids) { CheckPlanner(GridCases(), PlannerKind::kDp); }
TEST(PlannerPropertyTest, DpPlusOnRandomRectWorlds) {
  CheckPlanner(RectCases(), PlannerKind::kDpPlus);
}
TEST(PlannerPropertyTest, DpPlusOnRandomGrids) { CheckPlanner(GridCases(), PlannerKind::kDpPlus); }

// A path whenever visibility has one, also through passages narrower than a
// raster cell: the conservative raster behind skeleton, dp and dp_plus closes
// them (the tests above print how many such queries are missed).
TEST(PlannerPropertyTest, StrictCompletenessOnRandomRectWorlds) {
  // Sub-raster passages are settled by the planner's visibility fallback.
  for (PlannerKind kind : {PlannerKind::kSkeleton, PlannerKind::kDp, PlannerKind::kDpPlus}) {
    CheckPlanner(RectCases(), kind, /*strict=*/true);
  }
}

}  // namespace
}  // namespace dpnav
