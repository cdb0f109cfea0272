// Tests of core/raster.h: grids copied cell for cell, rectangle worlds
// rasterised conservatively and exactly (checked against a per-cell,
// per-box brute force), limits and errors.
#include "core/planning/raster.h"

#include <gtest/gtest.h>

#include <random>

#include "core/planning/collision.h"

namespace dpnav {
namespace {

// A cell is free iff it lies inside the map and no obstacle's open interior
// meets its closed square: the definition, tested cell by cell.
bool BruteForceFree(const RectWorld& w, double res, int i, int j) {
  const double x0 = i * res, x1 = (i + 1) * res, y0 = j * res, y1 = (j + 1) * res;
  if (x1 > w.width * (1 + 1e-12) || y1 > w.height * (1 + 1e-12)) return false;
  for (const Box& b : w.obstacles) {
    if (b.min.x() < x1 && x0 < b.max.x() && b.min.y() < y1 && y0 < b.max.y()) return false;
  }
  return true;
}

RectWorld RandomWorld(std::mt19937* rng, double width, double height, int n) {
  RectWorld w;
  w.name = "random";
  w.width = width;
  w.height = height;
  std::uniform_real_distribution<double> ux(-0.1 * width, width), uy(-0.1 * height, height);
  std::uniform_real_distribution<double> size(0.0, 0.25);
  for (int k = 0; k < n; ++k) {
    Vec2 lo(ux(*rng), uy(*rng));
    w.obstacles.push_back(Box{lo, lo + Vec2(size(*rng) * width, size(*rng) * height)});
  }
  return w;
}

TEST(RasterTest, PinchOnARasterVertexClosesTheDiagonal) {
  // Two boxes touching only at (4, 4), a raster vertex: the cells beside the
  // pinch, free by the open-box rule, are blocked so no diagonal step of the
  // skeleton crosses it.
  RectWorld w{"pinch", 8, 8, {Box{Vec2(0, 0), Vec2(4, 4)}, Box{Vec2(4, 4), Vec2(8, 8)}}};
  auto r = RasterizeMap(w, 1.0);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE(r->Free(3, 4));
  EXPECT_FALSE(r->Free(4, 3));
  EXPECT_TRUE(r->Free(2, 5));
  EXPECT_TRUE(r->Free(5, 2));
  EXPECT_TRUE(r->Free(3, 5));
}

TEST(RasterTest, GridIsCopiedCellForCell) {
  OccupancyGrid g;
  g.name = "g";
  g.width = 4;
  g.height = 3;
  g.resolution = 0.5;
  g.origin = Vec2(-1, 2);
  g.blocked = {0, 1, 0, 0,  //
               1, 0, 0, 1,  //
               0, 0, 1, 0};
  auto r = RasterizeMap(Map(g), 0.123);  // The resolution is ignored for grids.
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->width, 4);
  EXPECT_EQ(r->height, 3);
  EXPECT_DOUBLE_EQ(r->resolution, 0.5);
  EXPECT_EQ(r->origin, Vec2(-1, 2));
  EXPECT_TRUE(r->diagonal_pinch_blocked);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) EXPECT_EQ(r->Free(i, j), !g.Blocked(i, j)) << i << "," << j;
  EXPECT_EQ(r->CellCenter(1, 2), g.CellCenter(1, 2));
}

TEST(RasterTest, GridWithWrongCellCountIsRejected) {
  OccupancyGrid g;
  g.width = 4;
  g.height = 3;
  g.blocked.assign(11, 0);
  EXPECT_EQ(RasterizeMap(Map(g), 0).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RasterTest, BoxBlocksExactlyTheCellsItsInteriorMeets) {
  RectWorld w;
  w.width = 10;
  w.height = 10;
  w.obstacles.push_back(Box{Vec2(2, 2), Vec2(4, 4)});          // On cell lines.
  w.obstacles.push_back(Box{Vec2(6.5, 6.5), Vec2(6.6, 6.6)});  // Inside one cell.
  w.obstacles.push_back(Box{Vec2(8, 0), Vec2(8, 10)});         // Degenerate: no interior.
  auto r = RasterizeMap(Map(w), 1.0);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->width, 10);
  EXPECT_EQ(r->height, 10);
  EXPECT_FALSE(r->diagonal_pinch_blocked);
  int blocked = 0;
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) blocked += r->Free(i, j) ? 0 : 1;
  EXPECT_EQ(blocked, 5);
  EXPECT_FALSE(r->Free(2, 2));
  EXPECT_FALSE(r->Free(3, 3));
  EXPECT_TRUE(r->Free(4, 3));  // Touches the box's edge only.
  EXPECT_TRUE(r->Free(1, 2));
  EXPECT_TRUE(r->Free(4, 4));  // Touches a corner only.
  EXPECT_FALSE(r->Free(6, 6));
  EXPECT_TRUE(r->Free(8, 5));
}

TEST(RasterTest, RandomWorldsMatchBruteForceAndAreConservative) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    const double width = 50 + 200 * std::generate_canonical<double, 32>(rng);
    const double height = 50 + 200 * std::generate_canonical<double, 32>(rng);
    RectWorld w = RandomWorld(&rng, width, height, 1 + trial % 12);
    const double res = (trial % 15 == 0) ? 0 : 1.0 + 3 * std::generate_canonical<double, 32>(rng);
    auto r = RasterizeMap(Map(w), res);
    ASSERT_TRUE(r.ok()) << r.status();
    const double used = res == 0 ? DefaultRasterResolution(w) : res;
    EXPECT_DOUBLE_EQ(r->resolution, used);
    EXPECT_GE(r->width * used, width * (1 - 1e-9));
    EXPECT_GE(r->height * used, height * (1 - 1e-9));
    RectCollisionChecker checker(w);
    for (int j = 0; j < r->height; ++j) {
      for (int i = 0; i < r->width; ++i) {
        ASSERT_EQ(r->Free(i, j), BruteForceFree(w, used, i, j))
            << "trial " << trial << " cell " << i << "," << j;
        if (!r->Free(i, j)) continue;
        ASSERT_TRUE(checker.PointFree(r->CellCenter(i, j)));
        // Conservative: the centre-to-centre step to any free 8-neighbour is free.
        if (trial % 6 == 0) {
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di)
              if (r->Free(i + di, j + dj)) {
                ASSERT_TRUE(
                    checker.SegmentFree(r->CellCenter(i, j), r->CellCenter(i + di, j + dj)));
              }
        }
      }
    }
  }
}

TEST(RasterTest, DefaultResolutionGivesAbout1024Cells) {
  RectWorld w;
  w.width = 13000;
  w.height = 10000;
  EXPECT_DOUBLE_EQ(DefaultRasterResolution(w), 13000.0 / 1024);
  auto r = RasterizeMap(Map(w), 0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->width, 1024);
  EXPECT_EQ(r->height, 788);  // 787.7 rounded up; the partial top row is blocked.
  EXPECT_TRUE(r->Free(1023, 786));
  EXPECT_FALSE(r->Free(0, 787));
}

TEST(RasterTest, PartialCellsAtTheEdgeAreBlocked) {
  RectWorld w;
  w.width = 10.5;
  w.height = 3;
  auto r = RasterizeMap(Map(w), 1.0);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->width, 11);
  EXPECT_EQ(r->height, 3);
  for (int j = 0; j < 3; ++j) {
    EXPECT_TRUE(r->Free(9, j));
    EXPECT_FALSE(r->Free(10, j));
  }
}

TEST(RasterTest, BadResolutionAndLimits) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  EXPECT_EQ(RasterizeMap(Map(w), -1).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(RasterizeMap(Map(w), std::nan("")).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(RasterizeMap(Map(w), 1e-3).status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(RasterizeMap(Map(w), 1e-300).status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_TRUE(RasterizeMap(Map(w), 0.025).ok());  // 4000 x 4000 = 16M cells, within limit.
}

TEST(RasterTest, CellOfClampsToTheRaster) {
  Raster r;
  r.width = 10;
  r.height = 5;
  r.resolution = 2;
  r.origin = Vec2(1, 1);
  int i, j;
  r.CellOf(Vec2(4.5, 2.9), &i, &j);
  EXPECT_EQ(i, 1);
  EXPECT_EQ(j, 0);
  r.CellOf(Vec2(-100, 100), &i, &j);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(j, 4);
  r.CellOf(Vec2(21, 11), &i, &j);  // The far corner itself.
  EXPECT_EQ(i, 9);
  EXPECT_EQ(j, 4);
  r.CellOf(Vec2(std::nan(""), 3), &i, &j);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(j, 1);
}

}  // namespace
}  // namespace dpnav
