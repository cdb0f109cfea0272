// Tests of core/planning/map_edit.h: clears and blocks on rectangle worlds
// (checked point by point against the definition: inside some original
// obstacle and outside every clear box, or inside a block), grid cells a box
// covers (checked cell by cell against the open-square overlap), the order
// (blocks win), determinism and bad input.
#include "core/planning/map_edit.h"

#include <gtest/gtest.h>

#include <random>
#include <variant>

#include "testing/brute_force.h"

namespace dpnav {
namespace {

Box B(double x0, double y0, double x1, double y1) { return Box{Vec2(x0, y0), Vec2(x1, y1)}; }

bool InClosed(const Box& b, const Vec2& p) { return b.ContainsClosed(p); }

// The definition of a rectangle world's edited blocked set at a point off
// every box boundary (random continuous points are, almost surely).
bool ExpectedBlocked(const RectWorld& base, const MapEdit& edit, const Vec2& p) {
  for (const Box& b : edit.block) {
    if (InClosed(b, p)) return true;
  }
  for (const Box& c : edit.clear) {
    if (InClosed(c, p)) return false;
  }
  for (const Box& o : base.obstacles) {
    if (InClosed(o, p)) return true;
  }
  return false;
}

bool Blocked(const RectWorld& w, const Vec2& p) {
  for (const Box& o : w.obstacles) {
    if (InClosed(o, p)) return true;
  }
  return false;
}

TEST(MapEditTest, ClearInsideAnObstacleLeavesFourPieces) {
  std::vector<Box> out;
  SubtractBox(B(0, 0, 10, 10), B(4, 4, 6, 6), &out);
  ASSERT_EQ(out.size(), 4u);
  double area = 0;
  for (const Box& b : out) area += b.Width() * b.Height();
  EXPECT_DOUBLE_EQ(area, 100 - 4);
}

TEST(MapEditTest, ClearCoveringAnObstacleRemovesItWholly) {
  std::vector<Box> out;
  SubtractBox(B(2, 2, 4, 4), B(2, 2, 4, 4), &out);
  EXPECT_TRUE(out.empty());
  SubtractBox(B(2, 2, 4, 4), B(1, 1, 5, 5), &out);
  EXPECT_TRUE(out.empty());
}

TEST(MapEditTest, ClearTouchingAnObstacleKeepsIt) {
  std::vector<Box> out;
  SubtractBox(B(0, 0, 1, 1), B(1, 0, 2, 1), &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].min, Vec2(0, 0));
  EXPECT_EQ(out[0].max, Vec2(1, 1));
}

TEST(MapEditTest, ClearCutsAWallSegment) {
  std::vector<Box> out;
  SubtractBox(B(5, 0, 5, 10), B(4, 4, 6, 6), &out);  // A zero-width wall.
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].max.y(), 4);
  EXPECT_EQ(out[1].min.y(), 6);
}

TEST(MapEditTest, RandomRectWorldEditsMatchTheDefinition) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    testing::RandomRectOptions ro;
    ro.lattice = 0;
    RectWorld base = testing::RandomRectWorld(1000 + trial, ro);
    MapEdit edit;
    auto random_box = [&] {
      const double x0 = u(rng) * base.width, y0 = u(rng) * base.height;
      return B(x0, y0, x0 + (0.01 + u(rng) * 0.4) * base.width,
               y0 + (0.01 + u(rng) * 0.4) * base.height);
    };
    const int blocks = static_cast<int>(u(rng) * 3), clears = 1 + static_cast<int>(u(rng) * 3);
    for (int k = 0; k < blocks; ++k) edit.block.push_back(random_box());
    for (int k = 0; k < clears; ++k) edit.clear.push_back(random_box());
    absl::StatusOr<Map> edited = ApplyMapEdit(base, edit);
    ASSERT_TRUE(edited.ok()) << edited.status();
    const RectWorld& w = std::get<RectWorld>(*edited);
    EXPECT_TRUE(ValidateMap(w).ok());
    for (const Box& o : w.obstacles) {
      EXPECT_LE(o.min.x(), o.max.x());
      EXPECT_LE(o.min.y(), o.max.y());
    }
    for (int k = 0; k < 300; ++k) {
      const Vec2 p(u(rng) * base.width, u(rng) * base.height);
      ASSERT_EQ(Blocked(w, p), ExpectedBlocked(base, edit, p))
          << "trial " << trial << " at " << p.transpose();
    }
    absl::StatusOr<Map> again = ApplyMapEdit(base, edit);
    ASSERT_TRUE(again.ok());
    const RectWorld& w2 = std::get<RectWorld>(*again);
    ASSERT_EQ(w2.obstacles.size(), w.obstacles.size());
    for (size_t i = 0; i < w.obstacles.size(); ++i) {
      EXPECT_EQ(w2.obstacles[i].min, w.obstacles[i].min);
      EXPECT_EQ(w2.obstacles[i].max, w.obstacles[i].max);
    }
  }
}

TEST(MapEditTest, GridBoxCoversEveryCellItsOpenBoxOverlaps) {
  OccupancyGrid g;
  g.width = 5;
  g.height = 4;
  g.blocked.assign(20, 0);
  CellRange r = CellsOverlapping(g, B(0.5, 0.5, 1.5, 1.5));
  EXPECT_EQ(r.i0, 0);
  EXPECT_EQ(r.i1, 2);
  EXPECT_EQ(r.j0, 0);
  EXPECT_EQ(r.j1, 2);
  r = CellsOverlapping(g, B(1, 1, 2, 2));  // Exactly cell (1, 1).
  EXPECT_EQ(r.i0, 1);
  EXPECT_EQ(r.i1, 2);
  EXPECT_EQ(r.j0, 1);
  EXPECT_EQ(r.j1, 2);
  r = CellsOverlapping(g, B(-3, 3.5, 10, 9));  // Cut to the grid.
  EXPECT_EQ(r.i0, 0);
  EXPECT_EQ(r.i1, 5);
  EXPECT_EQ(r.j0, 3);
  EXPECT_EQ(r.j1, 4);
}

TEST(MapEditTest, RandomGridEditsMatchCellOverlap) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    testing::RandomGridOptions go;
    go.resolution = trial % 2 ? 0.25 : 1;
    go.origin = Vec2(trial % 3 - 1.0, 0.5);
    const OccupancyGrid base = testing::RandomGrid(500 + trial, go);
    const Box bounds = MapBounds(base);
    auto random_box = [&] {
      const double x0 = bounds.min.x() + u(rng) * bounds.Width();
      const double y0 = bounds.min.y() + u(rng) * bounds.Height();
      return B(x0, y0, x0 + 0.01 + u(rng) * bounds.Width() / 2,
               y0 + 0.01 + u(rng) * bounds.Height() / 2);
    };
    MapEdit edit;
    edit.block = {random_box()};
    edit.clear = {random_box(), random_box()};
    absl::StatusOr<Map> edited = ApplyMapEdit(base, edit);
    ASSERT_TRUE(edited.ok()) << edited.status();
    const OccupancyGrid& g = std::get<OccupancyGrid>(*edited);
    auto overlaps = [&](const Box& b, int i, int j) {
      return base.CellBox(i, j).InteriorsOverlap(b);
    };
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        bool expected = base.Blocked(i, j);
        for (const Box& c : edit.clear) expected = expected && !overlaps(c, i, j);
        for (const Box& b : edit.block) expected = expected || overlaps(b, i, j);
        ASSERT_EQ(g.Blocked(i, j), expected) << "trial " << trial << " cell " << i << "," << j;
      }
    }
  }
}

TEST(MapEditTest, BlockWinsOverClear) {
  RectWorld w;
  w.width = w.height = 10;
  MapEdit edit;
  edit.clear = {B(0, 0, 10, 10)};
  edit.block = {B(2, 2, 3, 3)};
  absl::StatusOr<Map> edited = ApplyMapEdit(w, edit);
  ASSERT_TRUE(edited.ok());
  EXPECT_TRUE(Blocked(std::get<RectWorld>(*edited), Vec2(2.5, 2.5)));
}

TEST(MapEditTest, BadBoxesAreRefused) {
  RectWorld w;
  w.width = w.height = 10;
  const double nan = std::nan("");
  for (const Box& bad : {B(nan, 0, 1, 1), B(0, 0, INFINITY, 1), B(1, 0, 1, 1), B(2, 0, 1, 1),
                         B(11, 0, 12, 1), B(-2, -2, 0, 0)}) {
    MapEdit edit;
    edit.block = {bad};
    EXPECT_EQ(ApplyMapEdit(w, edit).status().code(), absl::StatusCode::kInvalidArgument);
    edit.block.clear();
    edit.clear = {bad};
    EXPECT_EQ(ApplyMapEdit(w, edit).status().code(), absl::StatusCode::kInvalidArgument);
  }
  MapEdit many;
  many.block.assign(kMaxEditBoxes + 1, B(1, 1, 2, 2));
  EXPECT_EQ(ApplyMapEdit(w, many).status().code(), absl::StatusCode::kResourceExhausted);
  many.block.resize(kMaxEditBoxes);
  EXPECT_TRUE(ApplyMapEdit(w, many).ok());
}

}  // namespace
}  // namespace dpnav
