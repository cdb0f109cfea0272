// MinClearance against an independent computation: each path sampled every
// `step` along its length, each sample's distance to every obstacle box (or
// blocked cell) and to the border by clamping, the least kept. Distance is
// 1-Lipschitz along the path, so the exact minimum lies within step / 2 below
// the sampled one and never above it; the reported point must lie on the path
// and be that far from the blocked set.
#include "core/planning/path_clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

std::vector<Box> BlockedBoxes(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) return w->obstacles;
  const auto& g = std::get<OccupancyGrid>(map);
  std::vector<Box> out;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (g.Blocked(i, j)) {
        out.push_back(
            {g.origin + Vec2(i, j) * g.resolution, g.origin + Vec2(i + 1, j + 1) * g.resolution});
      }
    }
  }
  return out;
}

double PointDistance(const Map& map, const std::vector<Box>& boxes, const Vec2& p) {
  const Box b = MapBounds(map);
  double d = std::min({p.x() - b.min.x(), b.max.x() - p.x(), p.y() - b.min.y(), b.max.y() - p.y()});
  for (const Box& box : boxes) {
    const double dx = std::max({box.min.x() - p.x(), 0.0, p.x() - box.max.x()});
    const double dy = std::max({box.min.y() - p.y(), 0.0, p.y() - box.max.y()});
    d = std::min(d, std::hypot(dx, dy));
  }
  return std::max(d, 0.0);
}

void CheckMap(const Map& map, uint64_t seed, int* checked) {
  auto prepared = PreparedMap::Create(map, {});
  ASSERT_TRUE(prepared.ok());
  const std::vector<Box> boxes = BlockedBoxes(map);
  const Box bounds = MapBounds(map);
  const double step = 1e-3 * std::max(bounds.Width(), bounds.Height());
  std::mt19937_64 rng(seed);
  for (int q = 0; q < 4; ++q) {
    auto s = testing::RandomFreePoint(map, rng);
    auto g = testing::RandomFreePoint(map, rng);
    if (!s || !g) continue;
    PlanRequest req;
    req.start = *s;
    req.goal = *g;
    const PlanResult r = Plan(**prepared, req);
    if (!r.ok()) continue;
    const PathClearance c = MinClearance(map, r.path);
    double sampled = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i + 1 < r.path.size() || i == 0; ++i) {
      const Vec2 a = r.path[i], b = r.path.size() == 1 ? a : r.path[i + 1];
      const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
      for (int k = 0; k <= n; ++k) {
        sampled = std::min(sampled, PointDistance(map, boxes, a + (b - a) * (double(k) / n)));
      }
    }
    EXPECT_LE(c.clearance, sampled + 1e-9);
    EXPECT_GE(c.clearance, sampled - step / 2 - 1e-9);
    EXPECT_NEAR(PointDistance(map, boxes, c.where), c.clearance, 1e-9);
    ASSERT_LT(c.segment + 1, std::max<size_t>(r.path.size(), 2));
    const Vec2 a = r.path[c.segment], b = r.path[std::min(c.segment + 1, r.path.size() - 1)];
    EXPECT_NEAR(std::abs(testing::ExactOrientation(a, b, c.where) == 0 ? 0.0 : 1.0) *
                    ((c.where - a).norm() + (b - c.where).norm() - (b - a).norm()),
                0, 1e-6);
    ++*checked;
  }
}

TEST(PathClearanceTest, MatchesSampledDistanceOnRandomMaps) {
  int checked = 0;
  for (uint64_t seed = 1; seed <= 15; ++seed) {
    CheckMap(testing::RandomRectWorld(seed), seed, &checked);
    testing::RandomGridOptions o;
    o.min_size = 6;
    o.max_size = 16;
    CheckMap(testing::RandomGrid(seed, o), seed + 50, &checked);
  }
  EXPECT_GT(checked, 60);
}

TEST(PathClearanceTest, ClosedForm) {
  RectWorld w;
  w.width = 100;
  w.height = 50;
  w.obstacles.push_back({Vec2(40, 20), Vec2(60, 30)});
  // Passes 5 below the box's lower edge; 10 from the border at its ends.
  const PathClearance c = MinClearance(w, {Vec2(10, 15), Vec2(90, 15)});
  EXPECT_DOUBLE_EQ(c.clearance, 5);
  EXPECT_DOUBLE_EQ(c.where.y(), 15);
  // Diagonal past a corner: distance from (40, 20) to the line x + y = 50.
  const PathClearance d = MinClearance(w, {Vec2(10, 40), Vec2(40, 10)});
  EXPECT_NEAR(d.clearance, 10 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR((d.where - Vec2(35, 15)).norm(), 0, 1e-12);
  // Touching: 0.
  EXPECT_EQ(MinClearance(w, {Vec2(30, 20), Vec2(70, 20)}).clearance, 0);
}

}  // namespace
}  // namespace dpnav
