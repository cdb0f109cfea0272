// PlanWithClearance against the test's own geometry: every path sampled
// densely, each sample's distance to the obstacles and the border computed
// here. Where the path keeps less than c it must be inside a reported
// fallback passage; a fallback must be necessary (a brute-force flood fill
// over lattice points at least c from everything finds no way from start to
// goal) and its passage narrower than c; where the map has a way with c the
// path keeps c.
#include "core/planning/clearance_plan.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>
#include <vector>

#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "testing/clearance_worlds.h"

namespace dpnav {
namespace {

// Lattice points (spacing h) at least c from everything, 8-connected: is
// there a way from near `s` to near `g`? (An under-estimate of the c-free
// space's connectivity, good for "no way" when it has none at spacing h.)
bool LatticeConnected(const RectWorld& w, const Vec2& s, const Vec2& g, double c, double h) {
  const int nx = static_cast<int>(w.width / h) + 1, ny = static_cast<int>(w.height / h) + 1;
  std::vector<char> ok(nx * ny), seen(nx * ny);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) ok[j * nx + i] = testing::RectDistance(w, Vec2(i * h, j * h)) >= c;
  }
  auto idx = [&](const Vec2& p) {
    return static_cast<int>(std::round(p.y() / h)) * nx + static_cast<int>(std::round(p.x() / h));
  };
  std::queue<int> q;
  if (!ok[idx(s)]) return false;
  q.push(idx(s));
  seen[idx(s)] = 1;
  while (!q.empty()) {
    const int k = q.front();
    q.pop();
    if (k == idx(g)) return true;
    const int i = k % nx, j = k / nx;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int a = i + di, b = j + dj;
        if (a < 0 || b < 0 || a >= nx || b >= ny || !ok[b * nx + a] || seen[b * nx + a]) continue;
        seen[b * nx + a] = 1;
        q.push(b * nx + a);
      }
    }
  }
  return false;
}

struct Planned {
  ClearancePlanResult r;
  double sampled_min = 0;  // Over the samples outside every fallback passage.
};

Planned PlanAndCheck(const RectWorld& w, const Vec2& s, const Vec2& g, double c) {
  Planned out;
  const testing::ClearanceMaps maps = testing::PrepareForClearance(w, c);
  EXPECT_NE(maps.grown, nullptr);
  if (maps.grown == nullptr) return out;
  PlanRequest req;
  req.start = s;
  req.goal = g;
  auto r = PlanWithClearance(*maps.base, *maps.grown, req, c);
  EXPECT_TRUE(r.ok()) << r.status();
  out.r = *r;
  const Polyline& path = r->result.path;
  EXPECT_TRUE(r->result.ok());
  if (!r->result.ok()) return out;
  EXPECT_EQ(path.front(), s);
  EXPECT_EQ(path.back(), g);
  out.sampled_min = 1e300;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    EXPECT_TRUE(testing::BruteSegmentFree(w, path[i], path[i + 1]));
    bool in_passage = false;
    for (const ClearancePassage& p : r->fallbacks) {
      in_passage = in_passage ||
                   (static_cast<int>(i) >= p.first_vertex && static_cast<int>(i) < p.last_vertex);
    }
    const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).norm() / 0.01)));
    for (int k = 0; k <= n; ++k) {
      const double d =
          testing::RectDistance(w, path[i] + (path[i + 1] - path[i]) * (double(k) / n));
      if (!in_passage) out.sampled_min = std::min(out.sampled_min, d);
    }
  }
  EXPECT_GE(out.sampled_min, c - 1e-9);
  for (const ClearancePassage& p : r->fallbacks) {
    EXPECT_LT(p.clearance, c);  // Reported narrower than asked.
    double least = 1e300;
    for (int v = p.first_vertex; v < p.last_vertex; ++v) {
      const Vec2 a = path[v], b = path[v + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
      for (int k = 0; k <= n; ++k)
        least = std::min(least, testing::RectDistance(w, a + (b - a) * (double(k) / n)));
    }
    EXPECT_NEAR(p.clearance, least, 0.01);  // As reported (to the sampling).
  }
  return out;
}

TEST(ClearancePlanTest, NarrowGapIsTheReportedFallbackAndTheRestKeepsC) {
  const RectWorld w = testing::GappedWall(false);
  const double c = 5;
  const Vec2 s(20, 30), g(80, 30);
  ASSERT_FALSE(LatticeConnected(w, s, g, c, 0.25));  // The fallback is needed.
  const Planned p = PlanAndCheck(w, s, g, c);
  ASSERT_EQ(p.r.fallbacks.size(), 1u);
  // Through a 4-wide gap no path keeps more than 2; the skeleton's course
  // keeps that to within a small part of the gap.
  EXPECT_LE(p.r.fallbacks[0].clearance, 2 + 1e-9);
  EXPECT_GE(p.r.fallbacks[0].clearance, 1.5);
}

TEST(ClearancePlanTest, AWideEnoughWayIsTakenWithoutFallback) {
  const RectWorld w = testing::GappedWall(true);
  const double c = 5;
  const Vec2 s(20, 30), g(80, 30);
  ASSERT_TRUE(LatticeConnected(w, s, g, c, 0.25));
  const Planned p = PlanAndCheck(w, s, g, c);
  EXPECT_TRUE(p.r.fallbacks.empty());
  // Longer than the straight line through the narrow gap it avoids.
  EXPECT_GT(p.r.result.length, 60);
}

TEST(ClearancePlanTest, StartNearAWallFallsBackOnlyThere) {
  const RectWorld w = testing::GappedWall(true);
  const double c = 5;
  const Planned p = PlanAndCheck(w, Vec2(1, 30), Vec2(80, 30), c);
  ASSERT_GE(p.r.fallbacks.size(), 1u);
  EXPECT_EQ(p.r.fallbacks[0].first_vertex, 0);
}

TEST(ClearancePlanTest, RandomWorldsKeepCOutsideTheReportedPassages) {
  int planned = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    testing::RandomRectOptions o;
    o.max_obstacles = 6;
    const RectWorld w = testing::RandomRectWorld(seed, o);
    std::mt19937_64 rng(seed);
    auto base = PreparedMap::Create(w, {});
    ASSERT_TRUE(base.ok());
    for (int q = 0; q < 2; ++q) {
      auto s = testing::RandomFreePoint(w, rng), g = testing::RandomFreePoint(w, rng);
      if (!s || !g) continue;
      PlanRequest req;
      req.start = *s;
      req.goal = *g;
      if (!Plan(**base, req).ok()) continue;
      const double c = std::uniform_real_distribution<double>(0.5, 4)(rng);
      PlanAndCheck(w, *s, *g, c);
      ++planned;
    }
  }
  EXPECT_GT(planned, 8);
}

TEST(ClearancePlanTest, BadClearance) {
  RectWorld w;
  w.width = 10;
  w.height = 10;
  EXPECT_EQ(ClearanceMap(w, 0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ClearanceMap(w, -1).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ClearanceMap(w, std::nan("")).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace dpnav
