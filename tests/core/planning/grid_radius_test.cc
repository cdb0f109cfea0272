// A robot radius on grids (core/map.h InflateMap): a point is free for radius
// r when the square of half-side r around it meets no blocked cell's
// interior, i.e. the blocked cells grown by r into boxes. That is the disc
// rule exactly along edges and conservative by at most (sqrt(2) - 1) r at
// convex corners, so a corridor w cells wide stays open while 2r < w.
// Checked against an independent per-cell distance test, on corridors, on a
// 32 x 32 room map drawn here and on the shared room-64-64-8 benchmark.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/map.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

OccupancyGrid FromRows(const std::vector<std::string>& rows, double res = 1, Vec2 origin = {0, 0}) {
  OccupancyGrid g;
  g.name = "rows";
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.resolution = res;
  g.origin = origin;
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '#';
  return g;
}

// A room map like MovingAI's room-32-32-4: 3 x 3 rooms between one-cell
// walls, each wall piece between two junctions with one door cell.
OccupancyGrid RoomMap(uint64_t seed) {
  std::mt19937_64 rng(seed);
  OccupancyGrid g;
  g.name = "room-32-32-4";
  g.width = g.height = 32;
  g.blocked.assign(32 * 32, 0);
  auto set = [&](int i, int j, uint8_t v) { g.blocked[j * 32 + i] = v; };
  for (int k = 3; k < 32; k += 4) {
    for (int t = 0; t < 32; ++t) {
      set(k, t, 1);
      set(t, k, 1);
    }
  }
  std::uniform_int_distribution<int> door(0, 2);
  for (int k = 3; k < 32; k += 4) {
    for (int start = 0; start < 32; start += 4) {
      set(k, start + door(rng), 0);  // A door in the vertical wall x = k.
      set(start + door(rng), k, 0);  // And in the horizontal wall y = k.
    }
  }
  return g;
}

// Independent: the distances from p to the nearest blocked cell, Euclidean
// and L-infinity (cells as closed squares).
void DistancesToBlocked(const OccupancyGrid& g, const Vec2& p, double* euclid, double* linf) {
  *euclid = *linf = INFINITY;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (!g.blocked[j * g.width + i]) continue;
      const Box c = g.CellBox(i, j);
      const double dx = std::max({c.min.x() - p.x(), 0.0, p.x() - c.max.x()});
      const double dy = std::max({c.min.y() - p.y(), 0.0, p.y() - c.max.y()});
      *euclid = std::min(*euclid, std::hypot(dx, dy));
      *linf = std::min(*linf, std::max(dx, dy));
    }
  }
}

PrepareOptions WithRadius(double r) {
  PrepareOptions o;
  o.robot_radius = r;
  return o;
}

PlanResult PlanOn(const PreparedMap& m, PlannerKind kind, const Vec2& s, const Vec2& g) {
  PlanRequest req;
  req.start = s;
  req.goal = g;
  req.planner = kind;
  return Plan(m, req);
}

// The distance between segment a-b and a closed box: 0 when they meet, else
// attained at an end of the segment or a corner of the box.
double SegmentBoxDistance(const Vec2& a, const Vec2& b, const Box& box) {
  auto point_box = [&](const Vec2& p) {
    const double dx = std::max({box.min.x() - p.x(), 0.0, p.x() - box.max.x()});
    const double dy = std::max({box.min.y() - p.y(), 0.0, p.y() - box.max.y()});
    return std::hypot(dx, dy);
  };
  auto point_segment = [&](const Vec2& p) {
    const Vec2 d = b - a;
    const double t =
        d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return (a + t * d - p).norm();
  };
  // Closed Liang-Barsky: does the segment meet the closed box?
  double t0 = 0, t1 = 1;
  bool meets = true;
  for (int k = 0; k < 2 && meets; ++k) {
    const double d = b[k] - a[k];
    if (d == 0) {
      meets = a[k] >= box.min[k] && a[k] <= box.max[k];
      continue;
    }
    double ta = (box.min[k] - a[k]) / d, tb = (box.max[k] - a[k]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    meets = t0 <= t1;
  }
  if (meets) return 0;
  double best = std::min(point_box(a), point_box(b));
  for (const Vec2& c :
       {box.min, box.max, Vec2(box.min.x(), box.max.y()), Vec2(box.max.x(), box.min.y())}) {
    best = std::min(best, point_segment(c));
  }
  return best;
}

// The radius rule, independently: the disc of radius r around every point of
// the path overlaps no blocked cell (touching is allowed; 1e-9 relative slack
// for the rounding of the grown boxes' corners, e.g. 2.9 = 3 - 0.1).
void ExpectDiscClear(const OccupancyGrid& g, const Polyline& path, double r) {
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        if (!g.blocked[j * g.width + i]) continue;
        ASSERT_GE(SegmentBoxDistance(path[k], path[k + 1], g.CellBox(i, j)), r * (1 - 1e-9))
            << "segment " << k << " " << path[k].transpose() << " -> " << path[k + 1].transpose()
            << " and cell (" << i << ", " << j << ")";
      }
    }
  }
}

TEST(GridRadiusTest, RadiusZeroKeepsTheGrid) {
  const OccupancyGrid g = RoomMap(1);
  auto m = InflateMap(g, 0);
  ASSERT_TRUE(m.ok());
  ASSERT_TRUE(std::holds_alternative<OccupancyGrid>(*m));
  EXPECT_EQ(std::get<OccupancyGrid>(*m).blocked, g.blocked);
}

TEST(GridRadiusTest, FreePointsAreTheCellsGrownByR) {
  // A few blocked cells, a non-unit resolution and origin.
  const OccupancyGrid g =
      FromRows({"........", "..#.....", "..##..#.", "........", "#......."}, 0.5, Vec2(-1, 2));
  for (double r : {0.01, 0.1, 0.3}) {
    auto prepared = PreparedMap::Create(g, WithRadius(r));
    ASSERT_TRUE(prepared.ok()) << prepared.status();
    const CollisionChecker& c = (*prepared)->checker();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(-1, 3), uy(2, 4.5);
    int free_seen = 0, blocked_seen = 0;
    for (int k = 0; k < 4000; ++k) {
      const Vec2 p(ux(rng), uy(rng));
      double e, l;
      DistancesToBlocked(g, p, &e, &l);
      const bool free = c.PointFree(p);
      EXPECT_EQ(free, l > r) << "r " << r << " p " << p.transpose() << " linf " << l;
      if (free) {
        EXPECT_GE(e, r);  // Never a disc that overlaps a blocked cell.
      }
      // The bound: a point farther than r * sqrt(2) (Euclidean) is free.
      if (e > r * std::sqrt(2.0) * (1 + 1e-12)) {
        EXPECT_TRUE(free) << p.transpose();
      }
      (free ? free_seen : blocked_seen)++;
    }
    EXPECT_GT(free_seen, 1000);
    EXPECT_GT(blocked_seen, 100);
  }
}

TEST(GridRadiusTest, CorridorStaysOpenWhileTwoRIsBelowItsWidth) {
  // Two rooms joined by a corridor one cell wide (x = 4 .. 5), or three
  // cells wide (x = 3 .. 6).
  const std::vector<std::string> room(4, ".........");
  auto with_corridor = [&](const std::string& row) {
    std::vector<std::string> rows = room;
    for (int k = 0; k < 3; ++k) rows.push_back(row);
    rows.insert(rows.end(), room.begin(), room.end());
    return FromRows(rows);
  };
  const OccupancyGrid one = with_corridor("####.####");
  const OccupancyGrid three = with_corridor("###...###");
  const Vec2 s(4.5, 0.5), t(4.5, 10.5);
  for (const auto& [grid, width] : {std::pair{one, 1.0}, std::pair{three, 3.0}}) {
    for (double frac : {0.02, 0.3, 0.49, 0.5, 0.6}) {
      const double r = frac * width;
      auto m = PreparedMap::Create(grid, WithRadius(r));
      ASSERT_TRUE(m.ok()) << m.status();
      for (PlannerKind kind :
           {PlannerKind::kSkeleton, PlannerKind::kDpPlus, PlannerKind::kVisibility}) {
        const PlanResult res = PlanOn(**m, kind, s, t);
        SCOPED_TRACE(::testing::Message()
                     << "width " << width << " r " << r << " " << PlannerKindName(kind));
        if (2 * r < width) {
          ASSERT_TRUE(res.ok()) << PlanOutcomeName(res.outcome) << ": " << res.message;
          ExpectDiscClear(grid, res.path, r);
          // The finer raster keeps the corridor in the skeleton itself (up
          // to r = 0.3 w here; beyond, the visibility fallback may answer).
          if (frac <= 0.3) {
            EXPECT_FALSE(res.visibility_fallback);
          }
          if (kind != PlannerKind::kSkeleton) {
            EXPECT_NEAR(res.length, 10, 1e-9);
          }
        } else {
          EXPECT_EQ(res.outcome, PlanOutcome::kNoPath) << res.length;
        }
      }
    }
  }
}

// The reported case: on a 32 x 32 room map a hundredth of a cell used to turn
// almost every query into START_OCCUPIED or GOAL_OCCUPIED.
TEST(GridRadiusTest, SmallRadiusKeepsTheRoomMapOpen) {
  const OccupancyGrid g = RoomMap(2026);
  auto exact = PreparedMap::Create(g, PrepareOptions{});
  ASSERT_TRUE(exact.ok());
  std::vector<std::pair<int, int>> free_cells;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i)
      if (!g.Blocked(i, j)) free_cells.emplace_back(i, j);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<size_t> pick(0, free_cells.size() - 1);
  std::vector<std::pair<Vec2, Vec2>> queries;
  for (int k = 0; k < 100; ++k) {
    const auto a = free_cells[pick(rng)], b = free_cells[pick(rng)];
    queries.emplace_back(g.CellCenter(a.first, a.second), g.CellCenter(b.first, b.second));
  }
  for (double r : {0.01, 0.1}) {
    auto m = PreparedMap::Create(g, WithRadius(r));
    ASSERT_TRUE(m.ok()) << m.status();
    // A cell centre 0.5 from the nearest wall is free for r < 0.5.
    EXPECT_TRUE((*m)->checker().PointFree(g.CellCenter(0, 0)));
    EXPECT_TRUE((*m)->checker().SegmentFree(g.CellCenter(0, 0), g.CellCenter(2, 0)));
    int ok = 0;
    double worst = 1;
    for (const auto& [s, t] : queries) {
      const PlanResult base = PlanOn(**exact, PlannerKind::kVisibility, s, t);
      ASSERT_TRUE(base.ok());
      for (PlannerKind kind : {PlannerKind::kDp, PlannerKind::kDpPlus, PlannerKind::kVisibility}) {
        const PlanResult res = PlanOn(**m, kind, s, t);
        ASSERT_TRUE(res.ok()) << "r " << r << " " << PlannerKindName(kind) << ": "
                              << PlanOutcomeName(res.outcome) << " " << res.message;
        ExpectDiscClear(g, res.path, r);
        EXPECT_GE(res.length, base.length * (1 - 1e-9));
        if (kind == PlannerKind::kVisibility) {
          ++ok;
          worst = std::max(worst, res.length / base.length);
        }
      }
    }
    EXPECT_EQ(ok, 100);
    std::printf("room-32-32-4, r = %.2f: %d/100 OK, worst visibility length / r=0 optimum %.4f\n",
                r, ok, worst);
  }
}

TEST(GridRadiusTest, SharedRoomMapWithRadius) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string dir = shared + "/maps/movingai/";
  auto map = ReadMapFile(dir + "room-64-64-8.map");
  ASSERT_TRUE(map.ok()) << map.status();
  auto scen = ReadScenarioFile(dir + "room-64-64-8-random-1.scen");
  ASSERT_TRUE(scen.ok()) << scen.status();
  const OccupancyGrid& g = std::get<OccupancyGrid>(*map);
  for (double r : {0.01, 0.1}) {
    auto m = PreparedMap::Create(*map, WithRadius(r));
    ASSERT_TRUE(m.ok()) << m.status();
    int ok = 0;
    for (size_t k = 0; k < scen->size() && k < 40; ++k) {
      const auto [s, t] = QueryPoints(MapFormat::kMovingAi, (*scen)[k]);
      const PlanResult res = PlanOn(**m, PlannerKind::kDpPlus, s, t);
      ASSERT_TRUE(res.ok()) << "query " << k << ": " << PlanOutcomeName(res.outcome) << " "
                            << res.message;
      ExpectDiscClear(g, res.path, r);
      ++ok;
    }
    std::printf("room-64-64-8, r = %.2f: %d/40 OK; raster %d x %d, prepared in %.1f ms\n", r, ok,
                (*m)->stats().raster_width, (*m)->stats().raster_height, (*m)->stats().prepare_ms);
  }
}

}  // namespace
}  // namespace dpnav
