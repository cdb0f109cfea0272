#include "core/planning/dp_refiner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/time.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/collision.h"
#include "core/planning/internal/dp_taut.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "core/planning/visibility_graph.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

DpOptions Paper(double cell, int iterations = 1000) {
  DpOptions o;
  o.window = 3;
  o.cell_size = cell;
  o.max_iterations = iterations;
  o.tolerance = 1e-9;
  return o;
}

RectWorld RandomRectWorld(std::mt19937* rng, double size, int boxes, double max_side) {
  std::uniform_real_distribution<double> pos(0, size), side(0.05 * size, max_side);
  RectWorld w{"random", size, size, {}};
  for (int k = 0; k < boxes; ++k) {
    // Integer-ish coordinates, as in the paper worlds (mm).
    const double x = std::round(pos(*rng)), y = std::round(pos(*rng));
    const double sx = std::round(side(*rng)), sy = std::round(side(*rng));
    w.obstacles.push_back(Box{Vec2(x, y), Vec2(std::min(size, x + sx), std::min(size, y + sy))});
  }
  return w;
}

Vec2 RandomFreePoint(std::mt19937* rng, const CollisionChecker& c) {
  std::uniform_real_distribution<double> ux(c.bounds().min.x(), c.bounds().max.x());
  std::uniform_real_distribution<double> uy(c.bounds().min.y(), c.bounds().max.y());
  for (;;) {
    Vec2 p(ux(*rng), uy(*rng));
    if (c.PointFree(p)) return p;
  }
}

// A coarse 8-connected breadth-first path over an n x n lattice of points,
// each step a free segment: a stand-in for a skeleton path (free, wiggly,
// many vertices). Empty when the lattice does not connect s and g.
Polyline LatticePath(const CollisionChecker& c, const Vec2& s, const Vec2& g, int n) {
  const Box b = c.bounds();
  const double hx = b.Width() / n, hy = b.Height() / n;
  auto node = [&](int i, int j) {
    return Vec2(b.min.x() + (i + 0.5) * hx, b.min.y() + (j + 0.5) * hy);
  };
  auto nearest = [&](const Vec2& p) {
    int best = -1;
    double bd = INFINITY;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double d = (node(i, j) - p).squaredNorm();
        if (d < bd && c.SegmentFree(p, node(i, j))) bd = d, best = j * n + i;
      }
    return best;
  };
  const int src = nearest(s), dst = nearest(g);
  if (src < 0 || dst < 0) return {};
  std::vector<int> prev(n * n, -2);
  std::queue<int> q;
  q.push(src);
  prev[src] = -1;
  while (!q.empty()) {
    const int u = q.front();
    q.pop();
    if (u == dst) break;
    const int ui = u % n, uj = u / n;
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const int vi = ui + di, vj = uj + dj;
        if ((di == 0 && dj == 0) || vi < 0 || vj < 0 || vi >= n || vj >= n) continue;
        const int v = vj * n + vi;
        if (prev[v] != -2 || !c.SegmentFree(node(ui, uj), node(vi, vj))) continue;
        prev[v] = u;
        q.push(v);
      }
  }
  if (prev[dst] == -2) return {};
  Polyline path{g};
  for (int u = dst; u >= 0; u = prev[u]) path.push_back(node(u % n, u / n));
  path.push_back(s);
  std::reverse(path.begin(), path.end());
  return path;
}

// Every combination of W x W candidates (W = 3) for the inner via points:
// the exact optimum one DP sweep must find.
double BruteForceBest(const Polyline& path, const CollisionChecker& c, double cell) {
  const int inner = static_cast<int>(path.size()) - 2;
  std::vector<Vec2> off;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) off.push_back(Vec2(dx * cell, dy * cell));
  int combos = 1;
  for (int k = 0; k < inner; ++k) combos *= 9;
  double best = INFINITY;
  for (int code = 0; code < combos; ++code) {
    Polyline p{path.front()};
    int rest = code;
    bool ok = true;
    for (int k = 0; k < inner && ok; ++k) {
      p.push_back(path[k + 1] + off[rest % 9]);
      rest /= 9;
      ok = c.PointFree(p.back());
    }
    p.push_back(path.back());
    if (!ok) continue;
    double len = 0;
    for (size_t k = 1; k < p.size() && ok; ++k) {
      ok = c.SegmentFree(p[k - 1], p[k]);
      len += (p[k] - p[k - 1]).norm();
    }
    if (ok) best = std::min(best, len);
  }
  return best;
}

TEST(RefineDpTest, OneSweepMatchesBruteForce) {
  std::mt19937 rng(7);
  int compared = 0, improved = 0;
  for (int trial = 0; trial < 400; ++trial) {
    RectWorld w = RandomRectWorld(&rng, 100, 6, 30);
    auto checker = MakeCollisionChecker(w);
    const int inner = 2 + trial % 2;
    Polyline path{RandomFreePoint(&rng, *checker)};
    std::normal_distribution<double> step(0, 15);
    for (int k = 0; k < inner + 1 && path.size() < static_cast<size_t>(inner + 2); ++k) {
      // The next via point: a random free point that the last one sees.
      for (int tries = 0; tries < 50; ++tries) {
        Vec2 q = path.back() + Vec2(step(rng), step(rng));
        if (checker->PointFree(q) && checker->SegmentFree(path.back(), q)) {
          path.push_back(q);
          break;
        }
      }
    }
    if (path.size() != static_cast<size_t>(inner + 2)) continue;
    const double cell = std::uniform_real_distribution<double>(1, 8)(rng);
    Polyline out;
    PlanCounters counters;
    ASSERT_EQ(RefineDp(path, *checker, Paper(cell, 1), {}, &out, &counters), PlanOutcome::kOk);
    const double brute = BruteForceBest(path, *checker, cell);
    EXPECT_DOUBLE_EQ(PathLength(out), brute) << "trial " << trial;
    EXPECT_TRUE(checker->PathFree(out));
    EXPECT_EQ(counters.dp_iterations, 1u);
    EXPECT_GT(counters.collision_checks, 0u);
    ++compared;
    improved += brute < PathLength(path) - 1e-9;
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(improved, 100);  // The instances are not trivial.
}

// Random worlds and wiggly lattice paths: both refiners keep the endpoints,
// never lengthen, never collide.
void CheckNeverWorse(bool plus) {
  std::mt19937 rng(plus ? 11 : 12);
  int paths = 0;
  for (int trial = 0; trial < 60; ++trial) {
    RectWorld w = RandomRectWorld(&rng, 1000, 12, 250);
    auto checker = MakeCollisionChecker(w);
    const Vec2 s = RandomFreePoint(&rng, *checker), g = RandomFreePoint(&rng, *checker);
    const Polyline init = LatticePath(*checker, s, g, 24);
    if (init.empty() || !checker->PathFree(init)) continue;
    ++paths;
    Polyline out;
    PlanCounters counters;
    const DpOptions opt = Paper(1000 / 130.0, plus ? 200 : 1000);
    const PlanOutcome o = plus ? RefineDpPlus(init, *checker, opt, {}, &out, &counters)
                               : RefineDp(init, *checker, opt, {}, &out, &counters);
    ASSERT_EQ(o, PlanOutcome::kOk);
    ASSERT_GE(out.size(), 2u);
    EXPECT_EQ(out.front(), s);
    EXPECT_EQ(out.back(), g);
    EXPECT_TRUE(checker->PathFree(out)) << "trial " << trial;
    EXPECT_LE(PathLength(out), PathLength(init) + 1e-9);
    EXPECT_LT(PathLength(out), PathLength(init));  // Lattice paths are never taut.
    for (size_t k = 1; k < out.size(); ++k) EXPECT_NE(out[k], out[k - 1]);
  }
  EXPECT_GT(paths, 30);
}

TEST(RefineDpTest, NeverLongerAlwaysFree) { CheckNeverWorse(false); }
TEST(RefineDpPlusTest, NeverLongerAlwaysFree) { CheckNeverWorse(true); }

TEST(RefineDpTest, ExpiredDeadlineStillGivesAPath) {
  RectWorld w{"w", 10, 10, {Box{Vec2(4, 2), Vec2(6, 8)}}};
  auto checker = MakeCollisionChecker(w);
  const Polyline init{Vec2(0, 5), Vec2(2, 9), Vec2(5, 9), Vec2(8, 9), Vec2(10, 5)};
  const StopCondition expired(absl::InfinitePast(), nullptr);
  for (bool plus : {false, true}) {
    Polyline out;
    PlanCounters counters;
    const PlanOutcome o = plus ? RefineDpPlus(init, *checker, Paper(0.1), expired, &out, &counters)
                               : RefineDp(init, *checker, Paper(0.1), expired, &out, &counters);
    EXPECT_EQ(o, PlanOutcome::kDeadlineExceeded);
    ASSERT_GE(out.size(), 2u);
    EXPECT_TRUE(checker->PathFree(out));
    EXPECT_EQ(out.front(), init.front());
    EXPECT_EQ(out.back(), init.back());
  }
  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  Polyline out;
  EXPECT_EQ(RefineDp(init, *checker, Paper(0.1), cancelled, &out, nullptr),
            PlanOutcome::kCancelled);
  EXPECT_TRUE(checker->PathFree(out));
}

TEST(RefineDpTest, StopsWhenTheDeadlinePassesMidway) {
  // A long, slow refinement (tiny cells) with a deadline that fires during it.
  RectWorld w{"w", 1000, 1000, {Box{Vec2(400, 0), Vec2(600, 800)}}};
  auto checker = MakeCollisionChecker(w);
  const Polyline init = LatticePath(*checker, Vec2(10, 10), Vec2(990, 10), 40);
  ASSERT_FALSE(init.empty());
  int polls = 0;
  const StopCondition stop(absl::InfiniteFuture(), [&] { return ++polls > 5; });
  Polyline out;
  PlanCounters counters;
  EXPECT_EQ(RefineDp(init, *checker, Paper(0.01, 10000), stop, &out, &counters),
            PlanOutcome::kCancelled);
  EXPECT_TRUE(checker->PathFree(out));
  EXPECT_LT(PathLength(out), PathLength(init));
  EXPECT_LE(counters.dp_iterations, 5u);
}

TEST(RefineDpPlusTest, CancelledMidwayStillGivesAFreePath) {
  // A cluttered grid and a wiggly lattice path: the cancel check fires on its
  // third poll, inside the refinement.
  OccupancyGrid g;
  g.width = g.height = 120;
  g.blocked.assign(static_cast<size_t>(g.width) * g.height, 0);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pos(0, 110), side(1, 9);
  for (int k = 0; k < 160; ++k) {
    const int x = pos(rng), y = pos(rng), w = side(rng), h = side(rng);
    for (int j = y; j < y + h; ++j)
      for (int i = x; i < x + w; ++i) g.blocked[static_cast<size_t>(j) * g.width + i] = 1;
  }
  g.blocked[static_cast<size_t>(2) * g.width + 2] = 0;
  g.blocked[static_cast<size_t>(117) * g.width + 117] = 0;
  auto checker = MakeCollisionChecker(g);
  const Polyline init = LatticePath(*checker, Vec2(2.5, 2.5), Vec2(117.5, 117.5), 60);
  if (init.empty()) GTEST_SKIP() << "no lattice path in this random grid";
  int polls = 0;
  const StopCondition stop(absl::InfiniteFuture(), [&] { return ++polls >= 3; });
  Polyline out;
  const PlanOutcome o = RefineDpPlus(init, *checker, Paper(1, 200), stop, &out, nullptr);
  EXPECT_EQ(o, PlanOutcome::kCancelled);
  EXPECT_TRUE(checker->PathFree(out));
  EXPECT_EQ(out.front(), init.front());
  EXPECT_EQ(out.back(), init.back());
  EXPECT_LE(PathLength(out), PathLength(init) + 1e-9);
}

TEST(RefineDpPlusTest, ReachesTheExactOptimumAroundABox) {
  // s and g either side of a box; the initial path arcs far above it.
  RectWorld w{"w", 10, 10, {Box{Vec2(4, 2), Vec2(6, 8)}}};
  auto checker = MakeCollisionChecker(w);
  const Polyline init{Vec2(0, 5),   Vec2(1, 9), Vec2(3, 9.5), Vec2(5, 9),
                      Vec2(8, 9.7), Vec2(9, 7), Vec2(10, 5)};
  ASSERT_TRUE(checker->PathFree(init));
  Polyline out;
  ASSERT_EQ(RefineDpPlus(init, *checker, Paper(10 / 130.0, 200), {}, &out, nullptr),
            PlanOutcome::kOk);
  const Polyline expected{Vec2(0, 5), Vec2(4, 8), Vec2(6, 8), Vec2(10, 5)};
  EXPECT_EQ(out, expected);
  // The paper's DP gets close but, on its 0.077 lattice, not exact.
  Polyline dp;
  ASSERT_EQ(RefineDp(init, *checker, Paper(10 / 130.0), {}, &dp, nullptr), PlanOutcome::kOk);
  EXPECT_TRUE(checker->PathFree(dp));
  EXPECT_LT(PathLength(dp), PathLength(init));
  EXPECT_GE(PathLength(dp), 12.0 - 1e-12);
}

OccupancyGrid MakeGrid(const std::vector<std::string>& rows) {
  // rows[0] is j = 0.
  OccupancyGrid g;
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '#';
  return g;
}

TEST(RefineDpPlusTest, GridWrapsBlockedCellCorners) {
  auto g = MakeGrid({
      "..........",
      "..........",
      "....##....",
      "....##....",
      "....##....",
      "..........",
      "..........",
  });
  auto checker = MakeCollisionChecker(g);
  // Below the block, through cell centres.
  const Polyline init{Vec2(0.5, 3.5), Vec2(1.5, 1.5), Vec2(3.5, 0.5),
                      Vec2(6.5, 0.5), Vec2(8.5, 1.5), Vec2(9.5, 3.5)};
  ASSERT_TRUE(checker->PathFree(init));
  Polyline out;
  ASSERT_EQ(RefineDpPlus(init, *checker, Paper(1, 200), {}, &out, nullptr), PlanOutcome::kOk);
  const Polyline expected{Vec2(0.5, 3.5), Vec2(4, 2), Vec2(6, 2), Vec2(9.5, 3.5)};
  EXPECT_EQ(out, expected);
}

TEST(RefineDpPlusTest, GridNeverSqueezesThroughADiagonalPinch) {
  // Two blocks touching only at the vertex (5, 3): a path from the lower left
  // to the upper right must go around, not through the pinch.
  auto g = MakeGrid({
      "..........",
      "..........",
      "...##.....",
      ".....##...",
      "..........",
      "..........",
  });
  auto checker = MakeCollisionChecker(g);
  const Polyline init{Vec2(0.5, 0.5), Vec2(2.5, 1.5), Vec2(7.5, 1.5), Vec2(8.5, 3.5),
                      Vec2(9.5, 5.5)};
  ASSERT_TRUE(checker->PathFree(init));
  Polyline out;
  ASSERT_EQ(RefineDpPlus(init, *checker, Paper(1, 200), {}, &out, nullptr), PlanOutcome::kOk);
  EXPECT_TRUE(checker->PathFree(out));
  EXPECT_LT(PathLength(out), PathLength(init));
}

// With the map's visibility graph, dp_plus moves a path that passes the
// wrong side of obstacles to the exact optimum (the visibility planner's).
TEST(RefineDpPlusTest, WithTheVisibilityGraphReachesTheOptimum) {
  std::mt19937 rng(11);
  int improved = 0, queries = 0;
  for (int trial = 0; trial < 24; ++trial) {
    Map map;
    if (trial % 2 == 0) {
      map = RandomRectWorld(&rng, 100, 14, 25);
    } else {
      OccupancyGrid g;
      g.width = g.height = 40;
      std::bernoulli_distribution occupied(0.22);
      g.blocked.resize(static_cast<size_t>(g.width) * g.height);
      for (auto& c : g.blocked) c = occupied(rng);
      map = g;
    }
    auto checker = MakeCollisionChecker(map);
    auto graph = VisibilityGraph::Build(map, *checker);
    ASSERT_TRUE(graph.ok()) << graph.status();
    const DpOptions options = Paper(trial % 2 == 0 ? 100 / 130.0 : 1, 200);
    for (int q = 0; q < 4; ++q) {
      const Vec2 s = RandomFreePoint(&rng, *checker), g = RandomFreePoint(&rng, *checker);
      const Polyline init = LatticePath(*checker, s, g, 12);
      if (init.empty()) continue;
      Polyline best;
      ASSERT_EQ(graph->ShortestPath(s, g, *checker, {}, &best, nullptr), PlanOutcome::kOk);
      Polyline out;
      PlanCounters counters;
      ASSERT_EQ(RefineDpPlus(init, *checker, options, {}, &out, &counters, &*graph),
                PlanOutcome::kOk);
      ++queries;
      ASSERT_TRUE(testing::IsValidPath(map, out).ok()) << "trial " << trial << " query " << q;
      EXPECT_EQ(out.front(), s);
      EXPECT_EQ(out.back(), g);
      EXPECT_NEAR(PathLength(out), PathLength(best), 1e-9 * PathLength(best))
          << "trial " << trial << " query " << q;
      // Without the graph the same refinement is never shorter than that.
      Polyline plain;
      ASSERT_EQ(RefineDpPlus(init, *checker, options, {}, &plain, nullptr), PlanOutcome::kOk);
      EXPECT_GE(PathLength(plain), PathLength(out) - 1e-9);
      if (PathLength(plain) > PathLength(out) + 1e-9) ++improved;
    }
  }
  EXPECT_GT(queries, 60);
  std::printf("graph search shorter than the per-query corner search on %d of %d\n", improved,
              queries);
}

// A cancel inside the graph search still leaves a free path no longer than
// the initial one, and says why it stopped.
TEST(RefineDpPlusTest, CancelledInTheGraphSearchStillGivesAFreePath) {
  OccupancyGrid g;
  g.width = g.height = 80;
  g.blocked.assign(static_cast<size_t>(g.width) * g.height, 0);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pos(3, 72), side(1, 6);
  for (int k = 0; k < 70; ++k) {
    const int x = pos(rng), y = pos(rng), w = side(rng), h = side(rng);
    for (int j = y; j < y + h; ++j)
      for (int i = x; i < x + w; ++i) g.blocked[static_cast<size_t>(j) * g.width + i] = 1;
  }
  auto checker = MakeCollisionChecker(g);
  auto graph = VisibilityGraph::Build(g, *checker);
  ASSERT_TRUE(graph.ok());
  // Lattice points on cell corners (coordinates exact in binary, so the
  // checker's line tolerance and the exact validator agree).
  const Polyline init = LatticePath(*checker, Vec2(1.5, 1.5), Vec2(78.5, 78.5), 40);
  ASSERT_FALSE(init.empty());
  int polls = 0;
  // The first poll is on entry, the next ones inside the graph search.
  const StopCondition stop(absl::InfiniteFuture(), [&] { return ++polls >= 2; });
  Polyline out;
  const PlanOutcome o = RefineDpPlus(init, *checker, Paper(1, 200), stop, &out, nullptr, &*graph);
  EXPECT_EQ(o, PlanOutcome::kCancelled);
  EXPECT_GE(polls, 2);
  ASSERT_TRUE(testing::IsValidPath(Map(g), init).ok()) << testing::IsValidPath(Map(g), init);
  EXPECT_TRUE(testing::IsValidPath(Map(g), out).ok()) << testing::IsValidPath(Map(g), out);
  EXPECT_EQ(out.front(), init.front());
  EXPECT_EQ(out.back(), init.back());
  EXPECT_LE(PathLength(out), PathLength(init) + 1e-9);
}

// Grids get dp_plus's corner graph up to VisibilityGraph's own limits (it is
// built by a sweep per corner); rectangle worlds with more than
// PreparedMap::kRefinementCorners corners get none (their graph is built pair
// by pair), and dp_plus still plans there, without claiming an exact result.
TEST(RefineDpPlusTest, LargeRectWorldsPlanWithoutTheGraph) {
  OccupancyGrid big;
  big.width = big.height = 150;
  big.blocked.assign(static_cast<size_t>(big.width) * big.height, 0);
  RectWorld world{"dots", 150, 150, {}};
  for (int j = 1; j < big.height; j += 3) {
    for (int i = 1; i < big.width; i += 3) {
      big.blocked[static_cast<size_t>(j) * big.width + i] = 1;
      world.obstacles.push_back(Box{Vec2(i, j), Vec2(i + 1, j + 1)});
    }
  }
  ASSERT_GT(4 * world.obstacles.size(), PreparedMap::kRefinementCorners);
  PlanRequest req;
  req.start = Vec2(0.5, 0.5);
  req.goal = Vec2(147.5, 96.5);
  req.planner = PlannerKind::kDpPlus;
  ASSERT_FALSE(GridCollisionChecker(big).SegmentFree(req.start, req.goal));

  auto grid = PreparedMap::Create(big, PrepareOptions{});
  ASSERT_TRUE(grid.ok()) << grid.status();
  EXPECT_NE((*grid)->refinement_visibility().value_or(nullptr), nullptr);
  const PlanResult on_grid = Plan(**grid, req);
  ASSERT_TRUE(on_grid.ok()) << on_grid.message;
  EXPECT_TRUE(on_grid.exact);
  EXPECT_TRUE(testing::IsValidPath((*grid)->map(), on_grid.path).ok());

  auto prepared = PreparedMap::Create(world, PrepareOptions{});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  EXPECT_EQ((*prepared)->refinement_visibility().value_or(nullptr), nullptr);
  EXPECT_FALSE((*prepared)->visibility_built());
  const PlanResult r = Plan(**prepared, req);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_FALSE(r.exact);
  EXPECT_TRUE(testing::IsValidPath((*prepared)->map(), r.path).ok());
  EXPECT_LE(r.length, r.initial_length + 1e-9);
  // The same map as a grid: its exact optimum bounds dp_plus's result.
  EXPECT_GE(r.length, on_grid.length - 1e-9);

  RectWorld small{"w", 10, 10, {Box{Vec2(4, 2), Vec2(6, 8)}}};
  auto prepared_small = PreparedMap::Create(small, PrepareOptions{});
  ASSERT_TRUE(prepared_small.ok());
  EXPECT_NE((*prepared_small)->refinement_visibility().value_or(nullptr), nullptr);
}

TEST(HullChainTest, WrapsTheBSide) {
  std::vector<Vec2> pts{Vec2(4, 1), Vec2(6, 1), Vec2(5, 0.5), Vec2(5, 0.9)};
  std::vector<Vec2> chain;
  ASSERT_TRUE(planning_internal::HullChain(Vec2(0, 0), Vec2(10, 0), 1.0, &pts, &chain));
  EXPECT_EQ(chain, (std::vector<Vec2>{Vec2(4, 1), Vec2(6, 1)}));
  std::vector<Vec2> below{Vec2(4, -1), Vec2(6, -1), Vec2(5, -0.5)};
  chain.clear();
  ASSERT_TRUE(planning_internal::HullChain(Vec2(0, 0), Vec2(10, 0), -1.0, &below, &chain));
  EXPECT_EQ(chain, (std::vector<Vec2>{Vec2(4, -1), Vec2(6, -1)}));
  // An obtuse triangle: the chain may run backwards along a->c.
  std::vector<Vec2> back{Vec2(-2, 3), Vec2(1, 4)};
  chain.clear();
  ASSERT_TRUE(planning_internal::HullChain(Vec2(0, 0), Vec2(10, 0), 1.0, &back, &chain));
  EXPECT_EQ(chain, (std::vector<Vec2>{Vec2(-2, 3), Vec2(1, 4)}));
}

}  // namespace
}  // namespace dpnav

namespace dpnav {
namespace {

// The grid checker's segment test as first written (a plain walk over the
// cell-line crossings with std::floor / std::round and the point rule at
// every piece and crossing): the checker's faster walk must answer exactly
// as this does.
class ReferenceGridTest {
 public:
  explicit ReferenceGridTest(const OccupancyGrid& g) : g_(g) {}

  bool SegmentFree(const Vec2& a, const Vec2& b) const {
    const Box bounds{g_.origin,
                     g_.origin + Vec2(g_.width * g_.resolution, g_.height * g_.resolution)};
    if (!bounds.ContainsClosed(a) || !bounds.ContainsClosed(b)) return false;
    const Vec2 qa = (a - g_.origin) / g_.resolution, qb = (b - g_.origin) / g_.resolution;
    if (!PointFree(qa.x(), qa.y()) || !PointFree(qb.x(), qb.y())) return false;
    const double du = qb.x() - qa.x(), dv = qb.y() - qa.y();
    if (std::abs(du) <= kEps && std::abs(dv) <= kEps) return true;
    const int sx = du > 0 ? 1 : -1, sy = dv > 0 ? 1 : -1;
    const bool moves_x = std::abs(du) > kEps, moves_y = std::abs(dv) > kEps;
    double next_x =
        moves_x ? (du > 0 ? std::floor(qa.x() + kEps) + 1 : std::ceil(qa.x() - kEps) - 1) : 0;
    double next_y =
        moves_y ? (dv > 0 ? std::floor(qa.y() + kEps) + 1 : std::ceil(qa.y() - kEps) - 1) : 0;
    double t_prev = 0.0;
    while (true) {
      const double tx = moves_x ? (next_x - qa.x()) / du : INFINITY;
      const double ty = moves_y ? (next_y - qa.y()) / dv : INFINITY;
      const double t_next = std::min({tx, ty, 1.0});
      if (t_next > t_prev) {
        const double tm = 0.5 * (t_prev + t_next);
        if (!PointFree(qa.x() + du * tm, qa.y() + dv * tm)) return false;
      }
      if (t_next >= 1.0) break;
      if (!PointFree(qa.x() + du * t_next, qa.y() + dv * t_next)) return false;
      if (tx <= t_next + 1e-15) next_x += sx;
      if (ty <= t_next + 1e-15) next_y += sy;
      t_prev = t_next;
    }
    return true;
  }

 private:
  static constexpr double kEps = 1e-9;
  bool B(int i, int j) const { return g_.Blocked(i, j); }
  bool PointFree(double u, double v) const {
    if (!(u >= -kEps && v >= -kEps && u <= g_.width + kEps && v <= g_.height + kEps)) return false;
    const double ru = std::round(u), rv = std::round(v);
    const bool on_x = std::abs(u - ru) <= kEps, on_y = std::abs(v - rv) <= kEps;
    if (on_x && on_y) {
      const int i = static_cast<int>(ru), j = static_cast<int>(rv);
      const bool a = B(i - 1, j - 1), b = B(i, j - 1), c = B(i - 1, j), d = B(i, j);
      return !((a && b && c && d) || (a && d && !b && !c) || (b && c && !a && !d));
    }
    if (on_x) {
      const int i = static_cast<int>(ru), j = static_cast<int>(std::floor(v));
      return !(B(i - 1, j) && B(i, j));
    }
    if (on_y) {
      const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(rv);
      return !(B(i, j - 1) && B(i, j));
    }
    return !B(static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v)));
  }
  const OccupancyGrid& g_;
};

// The checker's grid segment test answers exactly as the reference walk, and
// dp_plus's view of it as the checker.
TEST(ObstacleViewTest, GridSegmentTestMatchesTheChecker) {
  std::mt19937 rng(5);
  int blocked_seen = 0, free_seen = 0;
  for (int trial = 0; trial < 40; ++trial) {
    OccupancyGrid g;
    g.width = 12 + trial % 7;
    g.height = 10 + trial % 5;
    if (trial % 4 == 3) {
      g.resolution = 0.05;
      g.origin = Vec2(-1.25, 3.5);
    }
    std::bernoulli_distribution occupied(0.15 + 0.05 * (trial % 5));
    g.blocked.resize(static_cast<size_t>(g.width) * g.height);
    for (auto& c : g.blocked) c = occupied(rng);
    GridCollisionChecker checker(g);
    const ReferenceGridTest reference(g);
    planning_internal::ObstacleView view(checker);
    std::uniform_int_distribution<int> ix(0, g.width), iy(0, g.height);
    std::uniform_real_distribution<double> ux(0, g.width), uy(0, g.height);
    auto point = [&](int kind) -> Vec2 {
      double x, y;
      switch (kind) {
        case 0:  // A vertex.
          x = ix(rng), y = iy(rng);
          break;
        case 1:  // A cell centre.
          x = ix(rng) + 0.5, y = iy(rng) + 0.5;
          break;
        case 2:  // On a row line.
          x = ux(rng), y = iy(rng);
          break;
        default:
          x = ux(rng), y = uy(rng);
          break;
      }
      return g.origin + Vec2(x, y) * g.resolution;
    };
    for (int k = 0; k < 3000; ++k) {
      const Vec2 a = point(k % 4);
      Vec2 b = point((k / 4) % 4);
      if (k % 11 == 0) {
        // Just off a line: inside and outside the tolerances the walk uses.
        const double tiny[] = {1e-10, -1e-10, 5e-7, -5e-7, 2e-6, -2e-6};
        b += Vec2(tiny[k % 6], tiny[(k / 6) % 6]) * g.resolution;
        if (!checker.bounds().ContainsClosed(b)) b = a;
      }
      if (k % 5 == 0) b = Vec2(a.x(), b.y());  // Axis-aligned.
      if (k % 7 == 0) {
        // Diagonal through vertices.
        const int n = 1 + k % 4;
        b = a + Vec2(n, (k % 2 ? n : -n)) * g.resolution;
      }
      const bool want = reference.SegmentFree(a, b);
      ASSERT_EQ(checker.SegmentFree(a, b), want)
          << "trial " << trial << " a=(" << a.x() << "," << a.y() << ") b=(" << b.x() << ","
          << b.y() << ")";
      ASSERT_EQ(view.SegmentFree(a, b), want) << "trial " << trial << " a=(" << a.x() << ","
                                              << a.y() << ") b=(" << b.x() << "," << b.y() << ")";
      (want ? free_seen : blocked_seen)++;
      if (view.SurelyBlocked(a, b)) {
        ASSERT_FALSE(want);
      }
    }
  }
  EXPECT_GT(free_seen, 10000);
  EXPECT_GT(blocked_seen, 10000);
}

}  // namespace
}  // namespace dpnav

namespace dpnav {
namespace {

// Length ratios to the optimum of one planner on a map's first queries;
// every path is checked by the independent brute-force validator.
struct Quality {
  int paths = 0;
  int failed = 0;
  double sum = 0;
  double max = 0;
  double mean() const { return paths > 0 ? sum / paths : 0; }
};

void Evaluate(const std::string& map_path, const std::string& scen_path, size_t limit,
              PlannerKind planner, Quality* q) {
  auto map = ReadMapFile(map_path);
  ASSERT_TRUE(map.ok()) << map.status();
  auto format = MapFormatFromPath(map_path);
  ASSERT_TRUE(format.ok());
  auto scen = ReadScenarioFile(scen_path);
  ASSERT_TRUE(scen.ok()) << scen.status();
  std::vector<OptimalEntry> optimal;
  if (*format == MapFormat::kMovingAi) {
    auto csv = ReadOptimalCsv(scen_path + ".optimal.csv");
    ASSERT_TRUE(csv.ok()) << csv.status();
    optimal = *csv;
  }
  auto prepared = PreparedMap::Create(*map, PrepareOptions{});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  for (size_t k = 0; k < scen->size() && k < limit; ++k) {
    const auto [s, g] = QueryPoints(*format, (*scen)[k]);
    const double best = *format == MapFormat::kMovingAi ? optimal[k].optimal : (*scen)[k].optimal;
    PlanRequest req;
    req.start = s;
    req.goal = g;
    req.planner = planner;
    const PlanResult r = Plan(**prepared, req);
    if (!r.ok()) {
      ++q->failed;
      continue;
    }
    ASSERT_TRUE(testing::IsValidPath((*prepared)->map(), r.path).ok())
        << map_path << " query " << k;
    ASSERT_EQ(r.path.front(), s);
    ASSERT_EQ(r.path.back(), g);
    ASSERT_GE(r.length, best * (1 - 1e-7)) << map_path << " query " << k;
    const double ratio = r.length / best;
    ++q->paths;
    q->sum += ratio;
    q->max = std::max(q->max, ratio);
  }
}

TEST(DpPlusQualityTest, PaperWorldsWithinTargets) {
  DPNAV_REQUIRE_SHARED(shared);
  Quality plus, paper;
  for (int obstacles : {5, 10, 20, 35, 55, 80, 110, 145, 185, 230}) {
    const std::string base = absl::StrCat(shared, "/worlds/paper/rect-",
                                          obstacles < 10    ? "00"
                                          : obstacles < 100 ? "0"
                                                            : "",
                                          obstacles, "-s2026");
    Evaluate(base + ".json", base + ".scen", 10, PlannerKind::kDpPlus, &plus);
    Evaluate(base + ".json", base + ".scen", 10, PlannerKind::kDp, &paper);
  }
  EXPECT_EQ(plus.failed, 0);
  EXPECT_EQ(plus.paths, 100);
  EXPECT_LE(plus.mean(), 1.003);
  EXPECT_LE(plus.max, 1.02);
  // The paper's DP is reported, not held to the targets.
  EXPECT_EQ(paper.paths, 100);
  std::printf("paper worlds: dp_plus mean %.5f max %.4f; dp mean %.5f max %.4f\n", plus.mean(),
              plus.max, paper.mean(), paper.max);
}

TEST(DpPlusQualityTest, MovingAiMapsWithinTargets) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string dir = shared + "/maps/movingai/";
  struct Case {
    const char* map;
    const char* scen;
    size_t limit;
  };
  // A few small and mid-sized maps (the full evaluation is in the benchmark
  // and bench/README.md).
  for (const Case& c : {Case{"room-64-64-8.map", "room-64-64-8-random-1.scen", 60},
                        Case{"random-64-64-20.map", "random-64-64-20-random-1.scen", 60},
                        Case{"den520d.map", "den520d-random-1.scen", 40},
                        Case{"ht_chantry.map", "ht_chantry-random-1.scen", 40}}) {
    Quality q;
    Evaluate(dir + c.map, dir + c.scen, c.limit, PlannerKind::kDpPlus, &q);
    EXPECT_EQ(q.failed, 0) << c.map;
    EXPECT_LE(q.mean(), 1.003) << c.map;
    EXPECT_LE(q.max, 1.02) << c.map;
    std::printf("%s: dp_plus mean %.5f max %.4f over %d\n", c.map, q.mean(), q.max, q.paths);
  }
}

}  // namespace
}  // namespace dpnav
