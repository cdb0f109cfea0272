// PlanWithClearanceWeight against the test's own geometry: the dial's two
// ends are the shortest and the skeleton path themselves, the clearance it
// asks for is w times the greatest clearance along the skeleton path as
// measured here, and every path keeps that clearance (sampled densely,
// distances computed here) outside the passages it reports, is free by a
// brute-force check and is never shorter than the shortest path.
#include "core/planning/clearance_dial.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "testing/clearance_worlds.h"

namespace dpnav {
namespace {

// Calls f(point, segment index) at points at most 0.01 apart along `path`.
template <typename F>
void Sample(const Polyline& path, F f) {
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
    for (int k = 0; k <= n; ++k) f(a + (b - a) * (static_cast<double>(k) / n), i);
  }
}

double DenseMaxClearance(const RectWorld& w, const Polyline& path) {
  double best = 0;
  Sample(path, [&](const Vec2& p, size_t) { best = std::max(best, testing::RectDistance(w, p)); });
  return best;
}

struct Fixture {
  RectWorld world;
  std::shared_ptr<const PreparedMap> base;
  PlanRequest request;
  PlanResult shortest, skeleton;
  double widest = 0;  // The skeleton path's greatest clearance, measured here.
};

Fixture Make(const RectWorld& w, const Vec2& s, const Vec2& g) {
  Fixture f;
  f.world = w;
  auto base = PreparedMap::Create(w, {});
  EXPECT_TRUE(base.ok()) << base.status();
  f.base = *base;
  f.request.start = s;
  f.request.goal = g;
  f.shortest = Plan(*f.base, f.request);
  PlanRequest sk = f.request;
  sk.planner = PlannerKind::kSkeleton;
  f.skeleton = Plan(*f.base, sk);
  if (f.skeleton.ok()) f.widest = DenseMaxClearance(w, f.skeleton.path);
  return f;
}

// The dial's promises at weight w; returns the path's length.
double CheckAt(const Fixture& f, double w) {
  auto r = PlanWithClearanceWeight(*f.base, f.request, w);
  EXPECT_TRUE(r.ok()) << r.status();
  if (!r.ok()) return 0;
  const PlanResult& p = r->plan.result;
  EXPECT_TRUE(p.ok()) << p.message;
  if (!p.ok()) return 0;
  EXPECT_EQ(p.path.front(), f.request.start);
  EXPECT_EQ(p.path.back(), f.request.goal);
  // The target: w times the route's greatest clearance, to the dial's
  // sampling (half of PathLength / kRouteClearanceSamples).
  const double step = PathLength(f.skeleton.path) / kRouteClearanceSamples;
  EXPECT_LE(r->clearance_target, w * (f.widest + 0.01) + 1e-9);
  EXPECT_GE(r->clearance_target, w * (f.widest - step / 2 - 0.01) - 1e-9);
  for (size_t i = 0; i + 1 < p.path.size(); ++i) {
    EXPECT_TRUE(testing::BruteSegmentFree(f.world, p.path[i], p.path[i + 1]))
        << "w=" << w << " segment " << i;
  }
  double kept = std::numeric_limits<double>::infinity();
  Sample(p.path, [&](const Vec2& q, size_t i) {
    for (const ClearancePassage& fb : r->plan.fallbacks) {
      if (static_cast<int>(i) >= fb.first_vertex && static_cast<int>(i) < fb.last_vertex) return;
    }
    kept = std::min(kept, testing::RectDistance(f.world, q));
  });
  EXPECT_GE(kept, r->clearance_target - 1e-9) << "w=" << w;
  for (const ClearancePassage& fb : r->plan.fallbacks) {
    EXPECT_LE(fb.clearance, r->clearance_target + 1e-9) << "w=" << w;
  }
  const double length = PathLength(p.path);
  EXPECT_NEAR(length, p.length, 1e-6);
  EXPECT_GE(length, f.shortest.length - 1e-6) << "w=" << w;
  return length;
}

TEST(ClearanceDialTest, ZeroIsTheShortestPathAndOneTheSkeletonPath) {
  const Fixture f = Make(testing::GappedWall(true), Vec2(20, 30), Vec2(80, 30));
  ASSERT_TRUE(f.shortest.ok());
  ASSERT_TRUE(f.skeleton.ok());
  auto zero = PlanWithClearanceWeight(*f.base, f.request, 0);
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(zero->plan.result.path, f.shortest.path);
  EXPECT_EQ(zero->clearance_target, 0);
  EXPECT_TRUE(zero->plan.fallbacks.empty());
  auto one = PlanWithClearanceWeight(*f.base, f.request, 1);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->plan.result.path, f.skeleton.path);
  ASSERT_EQ(one->plan.fallbacks.size(), 1u);
  EXPECT_EQ(one->plan.fallbacks[0].first_vertex, 0);
  EXPECT_EQ(one->plan.fallbacks[0].last_vertex, static_cast<int>(f.skeleton.path.size()) - 1);
  // The skeleton path is much wider than the shortest one, which grazes the
  // gap's corners.
  EXPECT_GT(f.widest, 10);
  CheckAt(f, 0);
  CheckAt(f, 1);
}

TEST(ClearanceDialTest, EveryWeightKeepsItsShareOfTheRoutesClearance) {
  // The shortest path grazes the narrow gap's lower corners; the skeleton
  // path climbs to the gap's middle.
  const Fixture f = Make(testing::GappedWall(true), Vec2(20, 10), Vec2(80, 10));
  ASSERT_TRUE(f.skeleton.ok());
  std::vector<double> lengths;
  for (double w = 0; w <= 1.0 + 1e-9; w += 0.125) lengths.push_back(CheckAt(f, std::min(w, 1.0)));
  // On one route, more clearance costs length: the lengths grow with the
  // weight, from the shortest path's to the skeleton path's.
  for (size_t k = 1; k < lengths.size(); ++k) EXPECT_GE(lengths[k], lengths[k - 1] - 1e-6) << k;
  EXPECT_GT(lengths.back(), lengths.front() + 10);
  EXPECT_NEAR(lengths.back(), f.skeleton.length, 1e-6);
}

TEST(ClearanceDialTest, RouteClearanceIsTheGreatestAlongThePath) {
  const RectWorld w = testing::GappedWall(true);
  // Along y = 50 from x = 2 to 98, through the wide gap: greatest in the
  // open halls, 10 from the top border (at x in [10, 38] and [62, 90]).
  const Polyline path = {Vec2(2, 50), Vec2(98, 50)};
  const double c = RouteClearance(w, path);
  EXPECT_LE(c, DenseMaxClearance(w, path) + 1e-9);
  EXPECT_GE(c, DenseMaxClearance(w, path) - 96.0 / kRouteClearanceSamples / 2 - 0.01);
  EXPECT_NEAR(c, 10, 1e-9);
  EXPECT_EQ(RouteClearance(w, {}), 0);
  EXPECT_NEAR(RouteClearance(w, {Vec2(10, 30)}), 10, 1e-12);
}

// On grids the dial measures points by its own ring search: against every
// blocked cell and the border, by brute force.
TEST(ClearanceDialTest, RouteClearanceOnGridsIsTheBruteForceDistance) {
  std::mt19937_64 rng(3);
  int points = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    testing::RandomGridOptions o;
    o.resolution = 0.25;
    o.origin = Vec2(-3, 2);
    const OccupancyGrid g = testing::RandomGrid(seed, o);
    const double w = g.width * g.resolution, h = g.height * g.resolution;
    for (int q = 0; q < 10; ++q) {
      const Vec2 p = g.origin + Vec2(std::uniform_real_distribution<double>(0, w)(rng),
                                     std::uniform_real_distribution<double>(0, h)(rng));
      double brute = std::min({p.x() - g.origin.x(), g.origin.x() + w - p.x(), p.y() - g.origin.y(),
                               g.origin.y() + h - p.y()});
      for (int j = 0; j < g.height; ++j) {
        for (int i = 0; i < g.width; ++i) {
          if (!g.Blocked(i, j)) continue;
          const Box b = g.CellBox(i, j);
          brute = std::min(brute, (p - p.cwiseMax(b.min).cwiseMin(b.max)).norm());
        }
      }
      EXPECT_NEAR(RouteClearance(g, {p}), std::max(brute, 0.0), 1e-12) << seed << " " << q;
      ++points;
    }
  }
  EXPECT_EQ(points, 200);
}

TEST(ClearanceDialTest, RandomWorldsKeepTheirShareOutsideTheReportedPassages) {
  int planned = 0;
  std::mt19937_64 rng(7);
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    testing::RandomRectOptions o;
    o.max_obstacles = 6;
    const RectWorld w = testing::RandomRectWorld(seed, o);
    auto s = testing::RandomFreePoint(w, rng), g = testing::RandomFreePoint(w, rng);
    if (!s || !g) continue;
    const Fixture f = Make(w, *s, *g);
    if (!f.shortest.ok() || !f.skeleton.ok()) continue;
    for (double weight : {0.2, 0.5, 0.9}) CheckAt(f, weight);
    ++planned;
  }
  EXPECT_GE(planned, 6);
}

TEST(ClearanceDialTest, BadWeightsAreInvalidArguments) {
  const Fixture f = Make(testing::GappedWall(true), Vec2(20, 30), Vec2(80, 30));
  for (double w : {-0.01, 1.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(PlanWithClearanceWeight(*f.base, f.request, w).status().code(),
              absl::StatusCode::kInvalidArgument)
        << w;
  }
}

TEST(ClearanceDialTest, AnUnreachableGoalIsTheOutcomeNotAnError) {
  RectWorld w = testing::GappedWall(true);
  w.obstacles.push_back({Vec2(48, 28), Vec2(52, 32)});
  w.obstacles.push_back({Vec2(48, 40), Vec2(52, 58)});
  const Fixture f = Make(w, Vec2(20, 30), Vec2(80, 30));
  auto r = PlanWithClearanceWeight(*f.base, f.request, 0.5);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->plan.result.outcome, PlanOutcome::kNoPath);
}

}  // namespace
}  // namespace dpnav
