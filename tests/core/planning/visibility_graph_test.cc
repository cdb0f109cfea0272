#include "core/planning/visibility_graph.h"

#include <cmath>
#include <filesystem>
#include <queue>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/collision.h"
#include "core/planning/internal/visibility_grid.h"
#include "core/planning/internal/visibility_tangent.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

using ::dpnav::testing::BruteSegmentFree;
using ::dpnav::testing::IsValidPath;

OccupancyGrid MakeGrid(const std::vector<std::string>& rows) {
  // rows[0] is j = 0 (lowest y); '#' is blocked.
  OccupancyGrid g;
  g.name = "grid";
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '#';
  return g;
}

struct Solved {
  PlanOutcome outcome;
  Polyline path;
  double length = 0;
};

// Builds the graph and answers one query, checking the path with the
// brute-force validator and its end points.
Solved Solve(const Map& map, const Vec2& start, const Vec2& goal) {
  auto checker = MakeCollisionChecker(map);
  auto graph = VisibilityGraph::Build(map, *checker);
  EXPECT_TRUE(graph.ok()) << graph.status();
  Solved s;
  PlanCounters counters;
  s.outcome = graph->ShortestPath(start, goal, *checker, {}, &s.path, &counters);
  if (s.outcome == PlanOutcome::kOk) {
    EXPECT_TRUE(IsValidPath(map, s.path).ok()) << IsValidPath(map, s.path);
    EXPECT_TRUE(checker->PathFree(s.path));
    EXPECT_EQ(s.path.front(), start);
    EXPECT_EQ(s.path.back(), goal);
    s.length = PathLength(s.path);
  }
  return s;
}

RectWorld World(double w, double h, std::vector<Box> boxes) {
  return RectWorld{"world", w, h, std::move(boxes)};
}
Box B(double x0, double y0, double x1, double y1) { return Box{Vec2(x0, y0), Vec2(x1, y1)}; }

// ---------------------------------------------------------------------------
// Hand-made cases with known optima.

TEST(VisibilityGraphTest, SingleBox) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  const Solved s = Solve(map, Vec2(2, 5), Vec2(8, 5));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 2 * std::sqrt(13.0) + 2, 1e-12);
  EXPECT_EQ(s.path.size(), 4u);
}

TEST(VisibilityGraphTest, DirectLineOfSightIsTwoPoints) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  // Sliding along the box's top edge is free.
  const Solved s = Solve(map, Vec2(1, 8), Vec2(9, 8));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_EQ(s.path.size(), 2u);
  EXPECT_DOUBLE_EQ(s.length, 8);
}

TEST(VisibilityGraphTest, UTrap) {
  // A U open to the left; the start sits inside it, the goal right of it.
  // Both ways out (around the bottom arm or the top arm) cost the same:
  // (10,10) -> (5,6) -> (5,5) -> (15,5) -> (18,10).
  const Map map = World(20, 20, {B(5, 5, 15, 6), B(14, 5, 15, 15), B(5, 14, 15, 15)});
  const Solved s = Solve(map, Vec2(10, 10), Vec2(18, 10));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, std::sqrt(41.0) + 1 + 10 + std::sqrt(34.0), 1e-12);
  EXPECT_EQ(s.path.size(), 5u);
}

TEST(VisibilityGraphTest, TouchingBoxesFormOneWall) {
  // A wall across the whole world made of two boxes that touch along y = 5:
  // no robot passes between them (core/collision.h).
  const Map map = World(10, 10, {B(4, 0, 6, 5), B(4, 5, 6, 10)});
  EXPECT_EQ(Solve(map, Vec2(1, 2), Vec2(9, 8)).outcome, PlanOutcome::kNoPath);
  // The same with a gap of 0.5 at the top: the way round the gap.
  const Solved s = Solve(World(10, 10, {B(4, 0, 6, 5), B(4, 5, 6, 9.5)}), Vec2(1, 2), Vec2(9, 8));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, std::hypot(3, 7.5) + 2 + std::hypot(3, 1.5), 1e-12);
}

TEST(VisibilityGraphTest, BoxFlushWithTheBorderClosesIt) {
  // The box's left side lies on the map's left border: no way along x = 0,
  // so the path goes round the box's right side.
  const Map map = World(10, 10, {B(0, 2, 4, 8)});
  const Solved s = Solve(map, Vec2(1, 1), Vec2(1, 9));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 6 + 2 * std::sqrt(10.0), 1e-12);
}

TEST(VisibilityGraphTest, CornerContactIsAPinch) {
  // Two boxes touching only at (5, 5), a wall across the world with the
  // borders: no way through the pinch.
  const Map map = World(10, 10, {B(0, 0, 5, 5), B(5, 5, 10, 10)});
  EXPECT_EQ(Solve(map, Vec2(1, 9), Vec2(9, 1)).outcome, PlanOutcome::kNoPath);
}

TEST(VisibilityGraphTest, StartAndGoalOnBoundaries) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  // Start on the box's left edge, goal on the map's right border.
  Solved s = Solve(map, Vec2(4, 5), Vec2(10, 5));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 10, 1e-12);
  // Start on a corner node, goal on another box corner.
  s = Solve(map, Vec2(4, 8), Vec2(6, 2));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 2 + 6, 1e-12);
  s = Solve(map, Vec2(4, 8), Vec2(8, 2));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 2 + std::sqrt(40.0), 1e-12);
  // Start in a map corner.
  s = Solve(map, Vec2(0, 0), Vec2(10, 10));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, std::sqrt(16.0 + 64) + std::sqrt(36.0 + 4), 1e-12);
}

TEST(VisibilityGraphTest, StartEqualsGoal) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  const Solved s = Solve(map, Vec2(4, 2), Vec2(4, 2));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_EQ(s.length, 0);
}

TEST(VisibilityGraphTest, EnclosedGoalHasNoPath) {
  const Map map = World(10, 10, {B(3, 3, 7, 4), B(3, 6, 7, 7), B(3, 3, 4, 7), B(6, 3, 7, 7)});
  EXPECT_EQ(Solve(map, Vec2(1, 1), Vec2(5, 5)).outcome, PlanOutcome::kNoPath);
  EXPECT_EQ(Solve(map, Vec2(5, 5), Vec2(1, 1)).outcome, PlanOutcome::kNoPath);
}

TEST(VisibilityGraphTest, GridDiagonalPinchIsNotPassed) {
  // Cells (1, 1) and (2, 2) blocked: vertex (2, 2) is a pinch. The straight
  // line x + y = 4 runs through it; the optimum wraps one of the cells.
  const Map map = MakeGrid({"....", ".#..", "..#.", "...."});
  const Solved s = Solve(map, Vec2(0.5, 3.5), Vec2(3.5, 0.5));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 2 * std::sqrt(6.5), 1e-12);
  // A pocket reachable only through a pinch.
  const Map pocket = MakeGrid({".#..", "#...", "...."});
  EXPECT_EQ(Solve(pocket, Vec2(0.5, 0.5), Vec2(3.5, 2.5)).outcome, PlanOutcome::kNoPath);
}

TEST(VisibilityGraphTest, GridRunningBetweenBlockedCellsIsBlocked) {
  // Two blocked cells sharing an edge form one obstacle: no sliding between.
  const Map map = MakeGrid({"...", ".#.", ".#.", "..."});
  const Solved s = Solve(map, Vec2(0.5, 1.5), Vec2(2.5, 2.5));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length,
              (Vec2(0.5, 1.5) - Vec2(1, 3)).norm() + (Vec2(2, 3) - Vec2(1, 3)).norm() +
                  (Vec2(2.5, 2.5) - Vec2(2, 3)).norm(),
              1e-12);
}

TEST(VisibilityGraphTest, GridWorldUnitsFollowResolutionAndOrigin) {
  OccupancyGrid g = MakeGrid({"...", ".#.", "..."});
  g.resolution = 0.5;
  g.origin = Vec2(-2, 3);
  const Map map = g;
  // Cell (1, 1) covers [-1.5, -1] x [3.5, 4].
  const Solved s = Solve(map, Vec2(-1.75, 3.25), Vec2(-0.75, 4.25));
  ASSERT_EQ(s.outcome, PlanOutcome::kOk);
  EXPECT_NEAR(s.length, 2 * std::sqrt(0.25 * 0.25 + 0.75 * 0.75), 1e-12);
}

TEST(VisibilityGraphTest, NodesAreTheConvexCorners) {
  // Rectangles: the corners with exactly one blocked quadrant, once each.
  {
    const Map map =
        World(10, 10, {B(1, 1, 3, 3), B(2, 2, 5, 4), B(0, 6, 2, 8), B(5, 6, 7, 8), B(7, 6, 9, 8)});
    auto checker = MakeCollisionChecker(map);
    auto g = VisibilityGraph::Build(map, *checker);
    ASSERT_TRUE(g.ok());
    std::vector<Vec2> nodes = g->nodes();
    auto has = [&](double x, double y) {
      return std::count(nodes.begin(), nodes.end(), Vec2(x, y)) == 1;
    };
    EXPECT_TRUE(has(1, 1) && has(3, 1) && has(1, 3) && has(2, 4) && has(5, 2) && has(5, 4));
    EXPECT_FALSE(has(3, 3)) << "inside the second box";
    EXPECT_FALSE(has(2, 2)) << "inside the first box";
    // (3, 2): the first box's edge meets the second box's bottom edge there:
    // a concave corner of the union, never a turning point.
    EXPECT_FALSE(has(3, 2));
    // Flush with the left border: the box's corners there are no corners of
    // the union (the outside covers the quadrants beyond them).
    EXPECT_TRUE(has(2, 6) && has(2, 8));
    EXPECT_FALSE(has(0, 6) || has(0, 8));
    // Touching boxes (5..7 and 7..9) form one box 5..9: (7, 6) and (7, 8)
    // lie on its edges.
    EXPECT_TRUE(has(5, 6) && has(5, 8) && has(9, 6) && has(9, 8));
    EXPECT_FALSE(has(7, 6) || has(7, 8));
    EXPECT_EQ(nodes.size(), 12u);
  }
  // Grids: vertices with exactly one blocked cell around them.
  {
    const Map map = MakeGrid({"....", ".#..", "..#.", "....", "##.."});
    auto checker = MakeCollisionChecker(map);
    auto g = VisibilityGraph::Build(map, *checker);
    ASSERT_TRUE(g.ok());
    const OccupancyGrid& grid = std::get<OccupancyGrid>(map);
    size_t expected = 0;
    for (int j = 0; j <= grid.height; ++j) {
      for (int i = 0; i <= grid.width; ++i) {
        const int n = grid.Blocked(i - 1, j - 1) + grid.Blocked(i, j - 1) + grid.Blocked(i - 1, j) +
                      grid.Blocked(i, j);
        const bool is_node = std::count(g->nodes().begin(), g->nodes().end(), Vec2(i, j)) == 1;
        EXPECT_EQ(is_node, n == 1) << i << "," << j;
        expected += n == 1;
      }
    }
    EXPECT_EQ(g->num_nodes(), expected);
    // (2, 2) is the pinch between (1, 1) and (2, 2): not a node.
    EXPECT_EQ(std::count(g->nodes().begin(), g->nodes().end(), Vec2(2, 2)), 0);
  }
}

TEST(VisibilityGraphTest, EmptyGraphAnswersLineOfSightOnly) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  auto checker = MakeCollisionChecker(map);
  VisibilityGraph empty;
  EXPECT_EQ(empty.num_nodes(), 0u);
  EXPECT_EQ(empty.num_edges(), 0u);
  Polyline path;
  PlanCounters counters;
  EXPECT_EQ(empty.ShortestPath(Vec2(1, 1), Vec2(9, 1), *checker, {}, &path, &counters),
            PlanOutcome::kOk);
  EXPECT_EQ(path.size(), 2u);
  EXPECT_EQ(empty.ShortestPath(Vec2(1, 5), Vec2(9, 5), *checker, {}, &path, &counters),
            PlanOutcome::kNoPath);
  EXPECT_TRUE(path.empty());
}

TEST(VisibilityGraphTest, StopConditionIsHonoured) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  auto checker = MakeCollisionChecker(map);
  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  EXPECT_EQ(VisibilityGraph::Build(map, *checker, cancelled).status().code(),
            absl::StatusCode::kCancelled);
  const StopCondition expired(absl::Now() - absl::Seconds(1), nullptr);
  EXPECT_EQ(VisibilityGraph::Build(map, *checker, expired).status().code(),
            absl::StatusCode::kDeadlineExceeded);
  auto g = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(g.ok());
  Polyline path;
  PlanCounters counters;
  EXPECT_EQ(g->ShortestPath(Vec2(1, 5), Vec2(9, 5), *checker, cancelled, &path, &counters),
            PlanOutcome::kCancelled);
  EXPECT_EQ(g->ShortestPath(Vec2(1, 5), Vec2(9, 5), *checker, expired, &path, &counters),
            PlanOutcome::kDeadlineExceeded);
  // A line of sight needs no search and is answered.
  EXPECT_EQ(g->ShortestPath(Vec2(1, 1), Vec2(9, 1), *checker, cancelled, &path, &counters),
            PlanOutcome::kOk);
}

TEST(VisibilityGraphTest, InvalidMapIsRejected) {
  OccupancyGrid g = MakeGrid({"..", ".."});
  g.blocked.pop_back();
  const Map bad = g;
  auto checker = MakeCollisionChecker(Map(MakeGrid({"..", ".."})));
  EXPECT_EQ(VisibilityGraph::Build(bad, *checker).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(VisibilityGraphTest, CountersAndSizes) {
  const Map map = World(10, 10, {B(4, 2, 6, 8)});
  auto checker = MakeCollisionChecker(map);
  auto g = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->num_nodes(), 4u);
  // Around one box, the four sides are the taut edges (diagonals cut it).
  EXPECT_EQ(g->num_edges(), 4u);
  EXPECT_GT(g->BytesHeld(), 4 * sizeof(Vec2));
  Polyline path;
  PlanCounters counters;
  ASSERT_EQ(g->ShortestPath(Vec2(2, 5), Vec2(8, 5), *checker, {}, &path, &counters),
            PlanOutcome::kOk);
  EXPECT_GT(counters.collision_checks, 1u);
  EXPECT_GT(counters.expanded_nodes, 0u);
}

TEST(VisibilityGraphTest, ConcurrentQueriesAgreeWithSequentialOnes) {
  // One graph, shared by threads (each has its own thread_local scratch).
  const Map map = testing::RandomRectWorld(77, {.min_obstacles = 20, .max_obstacles = 30});
  auto checker = MakeCollisionChecker(map);
  auto graph = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(graph.ok());
  std::mt19937_64 rng(77);
  std::vector<std::pair<Vec2, Vec2>> queries;
  for (int k = 0; k < 60; ++k) {
    auto s = testing::RandomFreePoint(map, rng), t = testing::RandomFreePoint(map, rng);
    ASSERT_TRUE(s && t);
    queries.emplace_back(*s, *t);
  }
  auto run = [&](std::vector<Polyline>* out) {
    for (const auto& [s, t] : queries) {
      Polyline path;
      PlanCounters counters;
      graph->ShortestPath(s, t, *checker, {}, &path, &counters);
      out->push_back(path);
    }
  };
  std::vector<Polyline> sequential, a, b;
  run(&sequential);
  std::thread ta(run, &a), tb(run, &b);
  ta.join();
  tb.join();
  EXPECT_EQ(a, sequential);
  EXPECT_EQ(b, sequential);
}

// ---------------------------------------------------------------------------
// The internal pieces against their definitions.

TEST(VisibilityGridWalkTest, AgreesWithTheCollisionCheckerOnEveryVertexPair) {
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    const OccupancyGrid g =
        testing::RandomGrid(seed, {.min_size = 2, .max_size = 7, .max_blobs = 2});
    GridCollisionChecker checker(g);
    planning_internal::PaddedGrid padded(g);
    for (int y0 = 0; y0 <= g.height; ++y0)
      for (int x0 = 0; x0 <= g.width; ++x0)
        for (int y1 = 0; y1 <= g.height; ++y1)
          for (int x1 = 0; x1 <= g.width; ++x1) {
            const bool want = checker.SegmentFree(Vec2(x0, y0), Vec2(x1, y1));
            ASSERT_EQ(padded.SegmentFree(x0, y0, x1, y1), want)
                << "seed " << seed << " (" << x0 << "," << y0 << ")-(" << x1 << "," << y1 << ")";
            ASSERT_EQ(BruteSegmentFree(g, Vec2(x0, y0), Vec2(x1, y1)), want)
                << "brute force, seed " << seed << " (" << x0 << "," << y0 << ")-(" << x1 << ","
                << y1 << ")";
          }
  }
}

TEST(VisibilityTangentTest, MatchesTheBitangentRuleForOneBox) {
  // For a lone box, an edge at a corner is taut when both of the corner's
  // box edges lie on one closed side of the edge's line, except when it
  // continues a box edge straight (no turn there, so never needed).
  const Box box = B(2, 3, 5, 7);
  const Vec2 corners[4] = {box.min, Vec2(box.max.x(), box.min.y()), box.max,
                           Vec2(box.min.x(), box.max.y())};
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coord(-4, 4);
  for (int c = 0; c < 4; ++c) {
    const Vec2& p = corners[c];
    planning_internal::LocalBlocking lb;
    lb.AddBox(box, p);
    const uint8_t q = lb.TangentQuadrants();
    ASSERT_EQ(__builtin_popcount(q), 1);
    const Vec2 n1 = corners[(c + 1) % 4] - p, n2 = corners[(c + 3) % 4] - p;
    for (int k = 0; k < 500; ++k) {
      const Vec2 u(coord(rng), coord(rng));
      if (u.isZero()) continue;
      auto cross = [&](const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
      const double c1 = cross(n1), c2 = cross(n2);
      // The edge must leave into free space (not into the box's quadrant).
      const bool into_box = box.ContainsOpen(p + 1e-3 * u);
      const bool extends_edge = (c1 == 0 && u.dot(n1) < 0) || (c2 == 0 && u.dot(n2) < 0);
      const bool want =
          !into_box && !extends_edge && ((c1 >= 0 && c2 >= 0) || (c1 <= 0 && c2 <= 0));
      EXPECT_EQ(planning_internal::Taut(q, u), want) << "corner " << c << " u " << u.transpose();
    }
  }
}

// ---------------------------------------------------------------------------
// Against an unpruned brute-force oracle on random small maps: every corner
// (grids: every free vertex touching a blocked cell) is a node, every pair
// tested with the brute-force segment test, Dijkstra.

void CompareWithOracle(const Map& map, uint64_t seed, int queries) {
  const testing::BruteShortestPaths oracle(map);
  auto checker = MakeCollisionChecker(map);
  auto graph = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(graph.ok()) << graph.status();
  std::mt19937_64 rng(seed);
  for (int k = 0; k < queries; ++k) {
    auto s = testing::RandomFreePoint(map, rng);
    auto t = testing::RandomFreePoint(map, rng);
    if (!s || !t) return;
    Polyline path;
    PlanCounters counters;
    const PlanOutcome o = graph->ShortestPath(*s, *t, *checker, {}, &path, &counters);
    const double want = oracle.Length(*s, *t);
    SCOPED_TRACE(::testing::Message() << MapName(map) << " query " << k << " from "
                                      << s->transpose() << " to " << t->transpose());
    if (want < 0) {
      EXPECT_EQ(o, PlanOutcome::kNoPath);
      continue;
    }
    ASSERT_EQ(o, PlanOutcome::kOk);
    EXPECT_TRUE(IsValidPath(map, path).ok()) << IsValidPath(map, path);
    EXPECT_EQ(path.front(), *s);
    EXPECT_EQ(path.back(), *t);
    EXPECT_NEAR(PathLength(path), want, 1e-9 * std::max(1.0, want));
  }
}

TEST(VisibilityGraphOracleTest, RandomRectWorlds) {
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    testing::RandomRectOptions o;
    o.lattice = seed % 3 == 0 ? 0 : 1;  // Some continuous worlds too.
    CompareWithOracle(testing::RandomRectWorld(seed, o), seed, 12);
  }
}

TEST(VisibilityGraphOracleTest, RandomGrids) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    testing::RandomGridOptions o{.min_size = 3, .max_size = 10};
    if (seed % 4 == 0) {
      o.resolution = 0.25;
      o.origin = Vec2(-3, 5);
    }
    CompareWithOracle(testing::RandomGrid(seed, o), seed, 10);
  }
}

// ---------------------------------------------------------------------------
// The shared reference optima.

TEST(VisibilityGraphSharedTest, PaperWorldsMatchTheScenarioOptima) {
  DPNAV_REQUIRE_SHARED(shared);
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(shared) / "worlds" / "paper";
  int worlds = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    auto map = ReadMapFile(entry.path().string());
    ASSERT_TRUE(map.ok()) << map.status();
    auto queries = ReadScenarioFile(fs::path(entry.path()).replace_extension(".scen").string());
    ASSERT_TRUE(queries.ok()) << queries.status();
    auto checker = MakeCollisionChecker(*map);
    auto graph = VisibilityGraph::Build(*map, *checker);
    ASSERT_TRUE(graph.ok()) << graph.status();
    for (const ScenarioQuery& q : *queries) {
      Polyline path;
      PlanCounters counters;
      ASSERT_EQ(graph->ShortestPath(q.start, q.goal, *checker, {}, &path, &counters),
                PlanOutcome::kOk)
          << entry.path();
      EXPECT_TRUE(IsValidPath(*map, path).ok()) << IsValidPath(*map, path);
      EXPECT_NEAR(PathLength(path), q.optimal, 1e-3 * q.optimal) << entry.path();
    }
    ++worlds;
  }
  EXPECT_EQ(worlds, 10);
}

TEST(VisibilityGraphSharedTest, MovingAiMapsMatchTheEuclideanOptima) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string dir = shared + "/maps/movingai/";
  for (const char* name : {"room-64-64-8", "random-64-64-20", "maze-128-128-2", "den520d"}) {
    auto map = ReadMapFile(dir + name + ".map");
    ASSERT_TRUE(map.ok()) << map.status();
    auto optima = ReadOptimalCsv(dir + name + "-random-1.scen.optimal.csv");
    ASSERT_TRUE(optima.ok()) << optima.status();
    auto checker = MakeCollisionChecker(*map);
    auto graph = VisibilityGraph::Build(*map, *checker);
    ASSERT_TRUE(graph.ok()) << graph.status();
    const size_t n = std::min<size_t>(50, optima->size());
    ASSERT_GE(n, 50u);
    for (size_t k = 0; k < n; ++k) {
      const OptimalEntry& e = (*optima)[k];
      Polyline path;
      PlanCounters counters;
      ASSERT_EQ(graph->ShortestPath(e.start, e.goal, *checker, {}, &path, &counters),
                PlanOutcome::kOk)
          << name << " line " << k;
      EXPECT_TRUE(IsValidPath(*map, path).ok())
          << name << " line " << k << ": " << IsValidPath(*map, path);
      EXPECT_NEAR(PathLength(path), e.optimal, 1e-6 * e.optimal) << name << " line " << k;
    }
  }
}

}  // namespace
}  // namespace dpnav
