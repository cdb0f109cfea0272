#include "core/planning/collision.h"

#include <random>

#include "gtest/gtest.h"
#include "testing/brute_force.h"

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
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 2), Vec2(10, 2)));  // Along the bottom edge.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 0), Vec2(2, 2)));   // Ends at a corner.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 4), Vec2(4, 0)));   // Touches the corner (2, 2) only.
  EXPECT_FALSE(c.SegmentFree(Vec2(0, 3), Vec2(10, 3)));
  EXPECT_FALSE(c.SegmentFree(Vec2(1, 1), Vec2(5, 5)));
  EXPECT_FALSE(c.PointFree(Vec2(3, 3)));
  EXPECT_TRUE(c.PointFree(Vec2(2, 3)));
  EXPECT_FALSE(c.SegmentFree(Vec2(-1, 0), Vec2(1, 1)));  // Leaves the map.
}

// The wall of the reproduction: one wall across a 1000 x 1000 world drawn in
// two pieces that touch along y = 500. The straight line through the seam
// (length 800) used to be free.
TEST(RectCollisionTest, WallInTwoPiecesHasNoGap) {
  RectWorld w{
      "w", 1000, 1000, {Box{Vec2(400, 0), Vec2(500, 500)}, Box{Vec2(400, 500), Vec2(500, 1000)}}};
  RectCollisionChecker c(w);
  EXPECT_FALSE(c.SegmentFree(Vec2(100, 500), Vec2(900, 500)));
  EXPECT_FALSE(c.PointFree(Vec2(450, 500)));
  EXPECT_FALSE(c.SegmentFree(Vec2(450, 500), Vec2(450, 500)));
  // Its outer boundary stays free: the corners and the sides.
  EXPECT_TRUE(c.PointFree(Vec2(400, 500)));
  EXPECT_TRUE(c.PointFree(Vec2(500, 500)));
  EXPECT_TRUE(c.SegmentFree(Vec2(400, 100), Vec2(400, 900)));
  EXPECT_TRUE(c.SegmentFree(Vec2(100, 400), Vec2(400, 500)));  // Ends on the side.
  // Flush with the bottom and top borders: no way along them either.
  EXPECT_FALSE(c.SegmentFree(Vec2(100, 0), Vec2(900, 0)));
  EXPECT_FALSE(c.PointFree(Vec2(450, 0)));
  EXPECT_TRUE(c.PointFree(Vec2(400, 0)));
  EXPECT_FALSE(c.SegmentFree(Vec2(100, 1000), Vec2(900, 1000)));
}

TEST(RectCollisionTest, BoxFlushWithTheBorderClosesIt) {
  RectWorld w{"w", 10, 10, {Box{Vec2(0, 2), Vec2(4, 8)}}};
  RectCollisionChecker c(w);
  EXPECT_FALSE(c.SegmentFree(Vec2(0, 1), Vec2(0, 9)));
  EXPECT_FALSE(c.PointFree(Vec2(0, 5)));
  EXPECT_TRUE(c.PointFree(Vec2(0, 2)));  // The union's corner.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 1), Vec2(0, 2)));
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 2), Vec2(4, 2)));  // Along its bottom.
  EXPECT_TRUE(c.PointFree(Vec2(10, 5)));               // The free border.
}

TEST(RectCollisionTest, CornerContactIsAPinch) {
  RectWorld w{"w", 10, 10, {Box{Vec2(2, 2), Vec2(5, 5)}, Box{Vec2(5, 5), Vec2(8, 8)}}};
  RectCollisionChecker c(w);
  EXPECT_FALSE(c.PointFree(Vec2(5, 5)));
  EXPECT_FALSE(c.SegmentFree(Vec2(2, 8), Vec2(8, 2)));     // Through the pinch.
  EXPECT_FALSE(c.SegmentFree(Vec2(2, 8), Vec2(5, 5)));     // Ending in it.
  EXPECT_TRUE(c.SegmentFree(Vec2(2, 8), Vec2(4.9, 5.1)));  // Beside it.
  EXPECT_TRUE(c.PointFree(Vec2(5, 2)));
  // Three boxes around a point leave one quadrant free: a concave corner, free.
  RectWorld three{
      "t",
      10,
      10,
      {Box{Vec2(2, 2), Vec2(5, 5)}, Box{Vec2(5, 5), Vec2(8, 8)}, Box{Vec2(5, 2), Vec2(8, 5)}}};
  RectCollisionChecker t(three);
  EXPECT_TRUE(t.PointFree(Vec2(5, 5)));
  EXPECT_TRUE(t.SegmentFree(Vec2(2, 8), Vec2(5, 5)));
  EXPECT_FALSE(t.SegmentFree(Vec2(5, 3), Vec2(5, 4)));  // The seam x = 5.
  // Four boxes around it: inside.
  three.obstacles.push_back(Box{Vec2(2, 5), Vec2(5, 8)});
  EXPECT_FALSE(RectCollisionChecker(three).PointFree(Vec2(5, 5)));
}

TEST(RectCollisionTest, SeamsAcrossOverlapsAndTJunctions) {
  // A long box below two pieces that meet at x = 5 on its top edge: the
  // point (5, 1) is covered on all sides.
  RectWorld w{
      "w",
      10,
      10,
      {Box{Vec2(0, 0), Vec2(10, 1)}, Box{Vec2(1, 1), Vec2(5, 2)}, Box{Vec2(5, 1), Vec2(9, 2)}}};
  RectCollisionChecker c(w);
  EXPECT_FALSE(c.PointFree(Vec2(5, 1)));
  EXPECT_FALSE(c.PointFree(Vec2(3, 1)));
  EXPECT_TRUE(c.PointFree(Vec2(0.5, 1)));  // On the long box's free top edge.
  EXPECT_TRUE(c.PointFree(Vec2(1, 1)));    // A concave corner.
  EXPECT_TRUE(c.SegmentFree(Vec2(0, 1.5), Vec2(1, 1.5)));
  EXPECT_TRUE(c.SegmentFree(Vec2(1, 2), Vec2(9, 2)));  // Along the pieces' top.
  EXPECT_FALSE(c.SegmentFree(Vec2(0.5, 1), Vec2(9.5, 1)));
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

// The checker against the tests' independent oracle (coordinate compression,
// tests/testing/brute_force.h) on random worlds drawn from touching pieces:
// split boxes, boxes flush with the border, boxes meeting at a corner.
TEST(RectCollisionTest, AgreesWithTheBruteForceOracleOnWorldsOfPieces) {
  int free_seen = 0, blocked_seen = 0, seam_points = 0;
  for (uint64_t seed = 1; seed <= 150; ++seed) {
    testing::RandomRectOptions o;
    o.lattice = seed % 3 == 0 ? 0 : 1;
    o.split_probability = 0.5;
    o.corner_contact_probability = 0.3;
    o.border_probability = 0.3;
    const RectWorld w = testing::RandomRectWorld(seed, o);
    const Map map = w;
    RectCollisionChecker c(w);
    std::mt19937_64 rng(seed);
    // Candidate points: random free points (many on edges and corners), and
    // every box corner and edge midpoint, free or not.
    std::vector<Vec2> pts;
    for (int k = 0; k < 30; ++k) {
      if (auto p = testing::RandomFreePoint(map, rng)) pts.push_back(*p);
    }
    for (const Box& b : w.obstacles) {
      pts.push_back(b.min);
      pts.push_back(b.max);
      pts.emplace_back(b.min.x(), b.max.y());
      pts.emplace_back(b.max.x(), b.min.y());
      pts.push_back(0.5 * (b.min + Vec2(b.max.x(), b.min.y())));
      pts.push_back(0.5 * (b.min + Vec2(b.min.x(), b.max.y())));
    }
    for (const Vec2& p : pts) {
      const bool want = testing::BrutePointFree(map, p);
      ASSERT_EQ(c.PointFree(p), want) << w.name << " point " << p.transpose();
      seam_points += !want && c.Inside(p);
    }
    for (size_t a = 0; a < pts.size(); ++a) {
      for (size_t b = a + 1; b < pts.size(); b += 3) {
        const bool want = testing::BruteSegmentFree(map, pts[a], pts[b]);
        ASSERT_EQ(c.SegmentFree(pts[a], pts[b]), want)
            << w.name << " segment " << pts[a].transpose() << " -> " << pts[b].transpose();
        (want ? free_seen : blocked_seen)++;
      }
    }
  }
  EXPECT_GT(free_seen, 2000);
  EXPECT_GT(blocked_seen, 2000);
  EXPECT_GT(seam_points, 200);
}

}  // namespace
}  // namespace dpnav
