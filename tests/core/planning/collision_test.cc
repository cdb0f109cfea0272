#include "core/planning/collision.h"

#include "gtest/gtest.h"

namespace dpnav {
namespace {

OccupancyGrid MakeGrid(const std::vector<std::string>& rows) {
  // rows[0] is j = 0 (lowest y).
  OccupancyGrid g;
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '#';
  return g;
}

TEST(RectCollisionTest, TouchingIsFreeEnteringIsNot) {
  RectWorld w{"w", 10, 10, {Box{Vec2(2, 2), Vec2(4, 4)}}};
  RectCollisionChecker c(w);
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 2), Vec2(10, 2)));   // Along the bottom edge.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 0), Vec2(2, 2)));    // Ends at a corner.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 4), Vec2(4, 0)));    // Touches the corner (2, 2) only.
  EXPECT_FALSE(c.SegmentFree(Vec2(0, 3), Vec2(10, 3)));
  EXPECT_FALSE(c.SegmentFree(Vec2(1, 1), Vec2(5, 5)));
  EXPECT_FALSE(c.PointFree(Vec2(3, 3)));
  EXPECT_TRUE(c.PointFree(Vec2(2, 3)));
  EXPECT_FALSE(c.SegmentFree(Vec2(-1, 0), Vec2(1, 1)));  // Leaves the map.
}

TEST(GridCollisionTest, DiagonalPinchIsBlocked) {
  auto g = MakeGrid({"#.", ".#"});
  GridCollisionChecker c(g);
  EXPECT_FALSE(c.SegmentFree(Vec2(0.5, 1.5), Vec2(1.5, 0.5)));  // Through the pinch.
  EXPECT_FALSE(c.PointFree(Vec2(1, 1)));
  EXPECT_TRUE(c.PointFree(Vec2(0.5, 1.5)));
}

TEST(GridCollisionTest, RunningBetweenBlockedCellsIsBlocked) {
  auto g = MakeGrid({"...", "#.#", "#.#", "..."});
  GridCollisionChecker c(g);
  EXPECT_TRUE(c.SegmentFree(Vec2(1, 0.5), Vec2(1, 3.5)));  // Along x=1: left blocked, right free.
  EXPECT_TRUE(c.SegmentFree(Vec2(1.5, 0.5), Vec2(1.5, 3.5)));
  EXPECT_FALSE(c.SegmentFree(Vec2(0.5, 0.5), Vec2(0.5, 3.5)));
  EXPECT_FALSE(c.SegmentFree(Vec2(0, 0.5), Vec2(0, 3.5)));  // The map's edge beside blocked cells.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 0.2), Vec2(3, 0.2)));
}

}  // namespace
}  // namespace dpnav
