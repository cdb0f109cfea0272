// Direct tests of dp_plus's bounded search over the prepared visibility graph
// (core/planning/internal/dp_vis): on random small rectangle worlds and grids
// it finds a path exactly when the brute-force shortest path (tests/testing,
// no visibility graph involved) is shorter than the bound, and that path is
// the brute-force optimum, runs from s to g with no repeated points and is
// valid by the brute-force checker; the stop condition ends it without a
// path; an empty graph answers only a straight line of sight.
#include "core/planning/internal/dp_vis.h"

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "absl/time/clock.h"
#include "core/planning/collision.h"
#include "core/planning/internal/dp_taut.h"
#include "core/planning/visibility_graph.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

using planning_internal::BoundedVisibilitySearch;
using planning_internal::ObstacleView;
using planning_internal::VisSearchStats;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Search {
  bool found = false;
  Polyline path;
  VisSearchStats stats;
};

Search RunSearch(const VisibilityGraph& graph, const CollisionChecker& checker,
                 const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                 const StopCondition& stop = {}) {
  Search r;
  r.found = BoundedVisibilitySearch(graph, checker, view, s, g, bound, stop, &r.path, &r.stats);
  return r;
}

void ExpectShortest(const Map& map, const Search& r, const Vec2& s, const Vec2& g, double want) {
  ASSERT_TRUE(r.found);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), s);
  EXPECT_EQ(r.path.back(), g);
  for (size_t k = 1; k < r.path.size(); ++k) EXPECT_NE(r.path[k - 1], r.path[k]) << k;
  EXPECT_TRUE(testing::IsValidPath(map, r.path).ok()) << testing::IsValidPath(map, r.path);
  EXPECT_NEAR(PathLength(r.path), want, 1e-9 * std::max(1.0, want));
}

void CompareWithBruteForce(const Map& map, uint64_t seed, int queries) {
  const testing::BruteShortestPaths oracle(map);
  auto checker = MakeCollisionChecker(map);
  auto graph = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(graph.ok()) << graph.status();
  ObstacleView view(*checker);
  view.Focus(checker->bounds());
  std::mt19937_64 rng(seed);
  for (int k = 0; k < queries; ++k) {
    const auto s = testing::RandomFreePoint(map, rng);
    const auto g = testing::RandomFreePoint(map, rng);
    if (!s || !g) return;
    if (*s == *g) continue;
    const double want = oracle.Length(*s, *g);
    for (const ObstacleView* v : std::array<const ObstacleView*, 2>{nullptr, &view}) {
      SCOPED_TRACE(::testing::Message() << MapName(map) << " seed " << seed << " query " << k
                                        << (v ? " with" : " without") << " the view, from "
                                        << s->transpose() << " to " << g->transpose());
      if (want < 0) {
        EXPECT_FALSE(RunSearch(*graph, *checker, v, *s, *g, kInf).found);
        continue;
      }
      // Unbounded, and bounded just above the optimum: the optimum.
      ExpectShortest(map, RunSearch(*graph, *checker, v, *s, *g, kInf), *s, *g, want);
      ExpectShortest(map, RunSearch(*graph, *checker, v, *s, *g, want * (1 + 1e-6) + 1e-9), *s, *g,
                     want);
      // Bounded just below it: nothing shorter exists.
      EXPECT_FALSE(RunSearch(*graph, *checker, v, *s, *g, want * (1 - 1e-6)).found);
    }
  }
}

TEST(DpVisTest, RandomRectWorldsMatchTheBruteForceOptimum) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    testing::RandomRectOptions o;
    o.lattice = seed % 3 == 0 ? 0 : 1;  // Touching and overlapping boxes, and continuous ones.
    CompareWithBruteForce(testing::RandomRectWorld(seed, o), seed, 10);
  }
}

TEST(DpVisTest, RandomGridsMatchTheBruteForceOptimum) {
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    testing::RandomGridOptions o{.min_size = 3, .max_size = 10};
    if (seed % 4 == 0) {
      o.resolution = 0.25;
      o.origin = Vec2(-3, 5);
    }
    CompareWithBruteForce(testing::RandomGrid(seed, o), seed, 10);
  }
}

TEST(DpVisTest, NonPositiveBoundFindsNothing) {
  const Map map = RectWorld{"empty", 10, 10, {}};
  auto checker = MakeCollisionChecker(map);
  auto graph = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(graph.ok());
  EXPECT_FALSE(RunSearch(*graph, *checker, nullptr, Vec2(1, 1), Vec2(9, 9), 0).found);
  EXPECT_FALSE(RunSearch(*graph, *checker, nullptr, Vec2(1, 1), Vec2(9, 9), -1).found);
  // The straight line, when it is shorter than the bound.
  ExpectShortest(map, RunSearch(*graph, *checker, nullptr, Vec2(1, 1), Vec2(9, 9), 100), Vec2(1, 1),
                 Vec2(9, 9), std::sqrt(128.0));
}

// Without the graph's corners only the straight segment can be found.
TEST(DpVisTest, EmptyGraphAnswersOnlyALineOfSight) {
  const RectWorld w{"wall", 100, 100, {Box{Vec2(45, 30), Vec2(55, 95)}}};
  const Map map = w;
  auto checker = MakeCollisionChecker(map);
  const VisibilityGraph empty;
  EXPECT_FALSE(RunSearch(empty, *checker, nullptr, Vec2(20, 50), Vec2(80, 50), kInf).found);
  ExpectShortest(map, RunSearch(empty, *checker, nullptr, Vec2(20, 10), Vec2(80, 20), kInf),
                 Vec2(20, 10), Vec2(80, 20), std::hypot(60.0, 10.0));
  // With it: around the wall's lower end (closed form, and brute force).
  auto graph = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(graph.ok());
  const Vec2 s(20, 50), g(80, 50);
  const double want = (Vec2(45, 30) - s).norm() + 10 + (g - Vec2(55, 30)).norm();
  EXPECT_NEAR(testing::BruteShortestPaths(map).Length(s, g), want, 1e-9 * want);
  ExpectShortest(map, RunSearch(*graph, *checker, nullptr, s, g, kInf), s, g, want);
}

TEST(DpVisTest, StopConditionEndsTheSearchWithoutAPath) {
  const RectWorld w{"wall", 100, 100, {Box{Vec2(45, 30), Vec2(55, 95)}}};
  const Map map = w;
  auto checker = MakeCollisionChecker(map);
  auto graph = VisibilityGraph::Build(map, *checker);
  ASSERT_TRUE(graph.ok());
  const Vec2 s(20, 50), g(80, 50);
  ASSERT_TRUE(RunSearch(*graph, *checker, nullptr, s, g, kInf).found);

  const Search cancelled = RunSearch(*graph, *checker, nullptr, s, g, kInf,
                                     StopCondition(absl::InfiniteFuture(), [] { return true; }));
  EXPECT_FALSE(cancelled.found);
  EXPECT_EQ(cancelled.stats.stopped, StopReason::kCancelled);

  const Search late = RunSearch(*graph, *checker, nullptr, s, g, kInf,
                                StopCondition(absl::Now() - absl::Seconds(1), {}));
  EXPECT_FALSE(late.found);
  EXPECT_EQ(late.stats.stopped, StopReason::kDeadlineExceeded);
}

}  // namespace
}  // namespace dpnav
