// Direct tests of dp_plus's corner search (core/planning/internal/dp_corridor):
// on random small rectangle worlds and grids, given every convex obstacle
// corner, the exact search (weight 1, no budget) finds a path shorter than
// the bound exactly when the brute-force shortest path (tests/testing) is
// shorter, and that path has the brute-force length and is valid by the
// brute-force checker; weighted searches stay within their factor of it; an
// empty budget and the stop condition end the search with no path.
#include "core/planning/internal/dp_corridor.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <variant>
#include <vector>

#include "absl/time/clock.h"
#include "core/planning/collision.h"
#include "core/planning/internal/dp_taut.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

using planning_internal::Corner;
using planning_internal::CorridorSearch;
using planning_internal::CorridorStats;
using planning_internal::ObstacleView;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint64_t kNoBudget = std::numeric_limits<uint64_t>::max();

// Every obstacle corner that is a free point by the brute-force test, with
// the quadrant its obstacle lies in (rect worlds: box corners; grids:
// vertices with exactly one of their four cells blocked, the map's outside
// counting as blocked). Built here from the map, not by ObstacleView.
std::vector<Corner> AllCorners(const Map& map) {
  std::vector<Corner> out;
  auto add = [&](const Vec2& p, int sx, int sy) {
    if (testing::BrutePointFree(map, p)) {
      out.push_back(Corner{p, static_cast<int8_t>(sx), static_cast<int8_t>(sy)});
    }
  };
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    for (const Box& b : w->obstacles) {
      add(b.min, +1, +1);
      add(Vec2(b.max.x(), b.min.y()), -1, +1);
      add(b.max, -1, -1);
      add(Vec2(b.min.x(), b.max.y()), +1, -1);
    }
    return out;
  }
  const auto& g = std::get<OccupancyGrid>(map);
  for (int j = 0; j <= g.height; ++j) {
    for (int i = 0; i <= g.width; ++i) {
      int blocked = 0, sx = 0, sy = 0;
      for (int dj = -1; dj <= 0; ++dj) {
        for (int di = -1; di <= 0; ++di) {
          if (g.Blocked(i + di, j + dj)) {
            ++blocked;
            sx = di == 0 ? +1 : -1;
            sy = dj == 0 ? +1 : -1;
          }
        }
      }
      if (blocked == 1) add(g.origin + Vec2(i * g.resolution, j * g.resolution), sx, sy);
    }
  }
  return out;
}

struct Search {
  bool found = false;
  Polyline path;
  CorridorStats stats;
};

Search RunSearch(const std::vector<Corner>& corners, const CollisionChecker& checker,
                 const ObstacleView* view, const Vec2& s, const Vec2& g, double bound,
                 double weight = 1, uint64_t max_checks = kNoBudget,
                 const StopCondition& stop = {}) {
  Search r;
  planning_internal::CorridorLimits limits;
  limits.bound = bound;
  limits.max_checks = max_checks;
  limits.max_relaxations = kNoBudget;
  limits.weight = weight;
  limits.max_edge = kInf;
  r.found = CorridorSearch(corners, checker, view, s, g, limits, stop, &r.path, &r.stats);
  return r;
}

// Every query between random free points of `map`, with and without the
// obstacle view, against the brute-force shortest path.
void CompareWithBruteForce(const Map& map, uint64_t seed, int queries) {
  const testing::BruteShortestPaths oracle(map);
  const std::vector<Corner> corners = AllCorners(map);
  auto checker = MakeCollisionChecker(map);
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
        EXPECT_FALSE(RunSearch(corners, *checker, v, *s, *g, 1e18).found);
        continue;
      }
      // A bound just above the optimum: found, and it is the optimum.
      const Search r = RunSearch(corners, *checker, v, *s, *g, want * (1 + 1e-6) + 1e-9);
      ASSERT_TRUE(r.found);
      ASSERT_GE(r.path.size(), 2u);
      EXPECT_EQ(r.path.front(), *s);
      EXPECT_EQ(r.path.back(), *g);
      EXPECT_TRUE(testing::IsValidPath(map, r.path).ok()) << testing::IsValidPath(map, r.path);
      EXPECT_NEAR(PathLength(r.path), want, 1e-9 * std::max(1.0, want));
      // A bound just below it: no path is shorter.
      EXPECT_FALSE(RunSearch(corners, *checker, v, *s, *g, want * (1 - 1e-6)).found);
      // Weighted: at most `weight` times the optimum, and still valid.
      const Search w = RunSearch(corners, *checker, v, *s, *g, 1e18, 1.5);
      ASSERT_TRUE(w.found);
      EXPECT_TRUE(testing::IsValidPath(map, w.path).ok()) << testing::IsValidPath(map, w.path);
      EXPECT_EQ(w.path.front(), *s);
      EXPECT_EQ(w.path.back(), *g);
      EXPECT_GE(PathLength(w.path), want * (1 - 1e-9));
      EXPECT_LE(PathLength(w.path), 1.5 * want * (1 + 1e-9) + 1e-9);
      // No segment test allowed: no path, not even the straight one.
      EXPECT_FALSE(RunSearch(corners, *checker, v, *s, *g, 1e18, 1, /*max_checks=*/0).found);
    }
  }
}

TEST(DpCorridorTest, RandomRectWorldsMatchTheBruteForceOptimum) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    testing::RandomRectOptions o;
    o.lattice = seed % 3 == 0 ? 0 : 1;  // Touching and overlapping boxes, and continuous ones.
    CompareWithBruteForce(testing::RandomRectWorld(seed, o), seed, 8);
  }
}

TEST(DpCorridorTest, RandomGridsMatchTheBruteForceOptimum) {
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    testing::RandomGridOptions o{.min_size = 3, .max_size = 10};
    if (seed % 4 == 0) {
      o.resolution = 0.25;
      o.origin = Vec2(-3, 5);
    }
    CompareWithBruteForce(testing::RandomGrid(seed, o), seed, 8);
  }
}

// The hand-made case: a wall between s and g; the shorter way round is over
// its lower end, at the brute-force length (closed form: two legs to the
// corner (50, 30)).
TEST(DpCorridorTest, TakesTheShorterSideOfAWall) {
  const RectWorld w{"wall", 100, 100, {Box{Vec2(45, 30), Vec2(55, 95)}}};
  const Map map = w;
  auto checker = MakeCollisionChecker(map);
  const Vec2 s(20, 50), g(80, 50);
  const Search r = RunSearch(AllCorners(map), *checker, nullptr, s, g, 1e18);
  ASSERT_TRUE(r.found);
  const double want = (Vec2(45, 30) - s).norm() + 10 + (g - Vec2(55, 30)).norm();
  EXPECT_NEAR(PathLength(r.path), want, 1e-9 * want);
  EXPECT_NEAR(PathLength(r.path), testing::BruteShortestPaths(map).Length(s, g), 1e-9 * want);
  EXPECT_TRUE(testing::IsValidPath(map, r.path).ok());
}

// A 30 x 30 array of small boxes across the diagonal: enough queue pops for
// the stop condition to be polled.
TEST(DpCorridorTest, StopConditionEndsTheSearchWithoutAPath) {
  RectWorld w{"array", 90, 90, {}};
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j) {
      w.obstacles.push_back(Box{Vec2(3 * i + 1, 3 * j + 1), Vec2(3 * i + 2.5, 3 * j + 2.5)});
    }
  }
  const Map map = w;
  auto checker = MakeCollisionChecker(map);
  const std::vector<Corner> corners = AllCorners(map);
  const Vec2 s(0.5, 0.5), g(89.5, 89.5);
  ASSERT_FALSE(checker->SegmentFree(s, g));

  const Search free_run = RunSearch(corners, *checker, nullptr, s, g, 1e18);
  ASSERT_TRUE(free_run.found);
  EXPECT_TRUE(testing::IsValidPath(map, free_run.path).ok());
  EXPECT_EQ(free_run.stats.stopped, StopReason::kNone);
  // Enough pops that the search polls `stop` before it ends.
  ASSERT_GT(free_run.stats.collision_checks, 512u);

  const Search cancelled = RunSearch(corners, *checker, nullptr, s, g, 1e18, 1, kNoBudget,
                                     StopCondition(absl::InfiniteFuture(), [] { return true; }));
  EXPECT_FALSE(cancelled.found);
  EXPECT_EQ(cancelled.stats.stopped, StopReason::kCancelled);

  const Search late = RunSearch(corners, *checker, nullptr, s, g, 1e18, 1, kNoBudget,
                                StopCondition(absl::Now() - absl::Seconds(1), nullptr));
  EXPECT_FALSE(late.found);
  EXPECT_EQ(late.stats.stopped, StopReason::kDeadlineExceeded);
}

}  // namespace
}  // namespace dpnav
