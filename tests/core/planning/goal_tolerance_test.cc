// PlanRequest::goal_tolerance against a brute-force oracle: on a grid with
// robot radius 0 the free space reachable from the start is the union of the
// closed squares of the free cells 4-connected to the start's cell (cells
// meeting only at a corner are pinched apart by the free-space rule), so the
// nearest reachable point's distance to the goal is the least distance from
// the goal to one of those squares. The planner's adjusted goal must be that
// far (to the stated accuracy, 1e-6 of the map's longer side), lie in one of
// those squares, and end the path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace dpnav {
namespace {

OccupancyGrid FromRows(const std::vector<std::string>& rows) {
  OccupancyGrid g;
  g.name = "rows";
  g.width = static_cast<int>(rows[0].size());
  g.height = static_cast<int>(rows.size());
  g.resolution = 1;
  g.origin = Vec2(0, 0);
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '@' ? 1 : 0;
  }
  return g;
}

struct Oracle {
  double distance = INFINITY;  // To the nearest reachable point.
  std::vector<uint8_t> reachable;
};

Oracle BruteForce(const OccupancyGrid& g, const Vec2& start, const Vec2& goal) {
  Oracle o;
  o.reachable.assign(g.blocked.size(), 0);
  const int si = static_cast<int>(std::floor(start.x())),
            sj = static_cast<int>(std::floor(start.y()));
  std::queue<std::pair<int, int>> q;
  o.reachable[sj * g.width + si] = 1;
  q.push({si, sj});
  while (!q.empty()) {
    const auto [i, j] = q.front();
    q.pop();
    const int di[] = {1, -1, 0, 0}, dj[] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= g.width || b >= g.height) continue;
      const size_t c = static_cast<size_t>(b) * g.width + a;
      if (g.blocked[c] || o.reachable[c]) continue;
      o.reachable[c] = 1;
      q.push({a, b});
    }
  }
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (!o.reachable[j * g.width + i]) continue;
      const double dx = std::max({i - goal.x(), 0.0, goal.x() - (i + 1)});
      const double dy = std::max({j - goal.y(), 0.0, goal.y() - (j + 1)});
      o.distance = std::min(o.distance, std::hypot(dx, dy));
    }
  }
  return o;
}

bool InReachableSquare(const OccupancyGrid& g, const Oracle& o, const Vec2& p) {
  constexpr double kEps = 1e-9;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (o.reachable[j * g.width + i] && p.x() >= i - kEps && p.x() <= i + 1 + kEps &&
          p.y() >= j - kEps && p.y() <= j + 1 + kEps) {
        return true;
      }
    }
  }
  return false;
}

PlanResult PlanWithTolerance(const PreparedMap& map, const Vec2& start, const Vec2& goal,
                             double tolerance, PlannerKind planner = PlannerKind::kSkeleton) {
  PlanRequest req;
  req.start = start;
  req.goal = goal;
  req.planner = planner;
  req.goal_tolerance = tolerance;
  return Plan(map, req);
}

// The case an outside client found: a wall across a 7 x 5 map, the goal on
// its far side. The nearest reachable point is on the wall's near face, 3.5
// away; a larger tolerance must not give a farther one.
TEST(GoalTolerance, NearestReachablePointAcrossAWall) {
  const OccupancyGrid g = FromRows({"...@...", "...@...", "...@...", "...@...", "...@..."});
  auto map = PreparedMap::Create(Map(g), PrepareOptions{});
  ASSERT_TRUE(map.ok()) << map.status();
  const double accuracy = 1e-6 * 7;
  for (const double tol : {3.6, 4.0, 5.0, 10.0, 100.0}) {
    for (const PlannerKind planner : {PlannerKind::kSkeleton, PlannerKind::kDpPlus,
                                      PlannerKind::kDp, PlannerKind::kVisibility}) {
      const PlanResult r = PlanWithTolerance(**map, Vec2(0.5, 2.5), Vec2(6.5, 2.5), tol, planner);
      ASSERT_EQ(r.outcome, PlanOutcome::kOk) << tol << " " << r.message;
      EXPECT_TRUE(r.goal_adjusted);
      const double d = (r.goal_used - Vec2(6.5, 2.5)).norm();
      EXPECT_NEAR(d, 3.5, 2 * accuracy)
          << "tolerance " << tol << " gave (" << r.goal_used.x() << ", " << r.goal_used.y() << ")";
      EXPECT_LE(r.goal_used.x(), 3 + 1e-9);
      ASSERT_FALSE(r.path.empty());
      EXPECT_EQ(r.path.back(), r.goal_used);
    }
  }
  // Under 3.5 nothing reachable is within reach.
  const PlanResult none = PlanWithTolerance(**map, Vec2(0.5, 2.5), Vec2(6.5, 2.5), 3.4);
  EXPECT_NE(none.outcome, PlanOutcome::kOk);
}

TEST(GoalTolerance, MatchesTheBruteForceOracleOnRandomGrids) {
  std::mt19937 rng(2026);
  int adjusted = 0, refused = 0;
  for (int round = 0; round < 60; ++round) {
    OccupancyGrid g = FromRows(std::vector<std::string>(10, std::string(12, '.')));
    std::bernoulli_distribution wall(0.35);
    for (uint8_t& c : g.blocked) c = wall(rng) ? 1 : 0;
    std::vector<int> free_cells;
    for (size_t k = 0; k < g.blocked.size(); ++k) {
      if (!g.blocked[k]) free_cells.push_back(static_cast<int>(k));
    }
    if (free_cells.empty()) continue;
    auto map = PreparedMap::Create(Map(g), PrepareOptions{});
    ASSERT_TRUE(map.ok()) << map.status();
    const double accuracy = 1e-6 * 12;
    for (int query = 0; query < 8; ++query) {
      const int c =
          free_cells[std::uniform_int_distribution<size_t>(0, free_cells.size() - 1)(rng)];
      const Vec2 start((c % g.width) + 0.5, (c / g.width) + 0.5);
      const Vec2 goal(std::uniform_real_distribution<double>(-2, 14)(rng),
                      std::uniform_real_distribution<double>(-2, 12)(rng));
      const double tol = std::uniform_real_distribution<double>(0.3, 6)(rng);
      const Oracle oracle = BruteForce(g, start, goal);
      if (std::abs(oracle.distance - tol) < 1e-3) continue;  // Too close to call.
      const PlanResult r = PlanWithTolerance(**map, start, goal, tol);
      SCOPED_TRACE(::testing::Message() << "round " << round << " start (" << start.x() << ", "
                                        << start.y() << ") goal (" << goal.x() << ", " << goal.y()
                                        << ") tolerance " << tol << " oracle " << oracle.distance);
      if (oracle.distance > tol) {
        EXPECT_NE(r.outcome, PlanOutcome::kOk) << r.message;
        ++refused;
        continue;
      }
      ASSERT_EQ(r.outcome, PlanOutcome::kOk) << r.message;
      const double d = (r.goal_used - goal).norm();
      EXPECT_GE(d, oracle.distance - 1e-9);
      EXPECT_LE(d, oracle.distance + 2 * accuracy);
      EXPECT_LE(d, tol);
      EXPECT_TRUE(InReachableSquare(g, oracle, r.goal_used));
      ASSERT_FALSE(r.path.empty());
      EXPECT_EQ(r.path.back(), r.goal_used);
      adjusted += r.goal_adjusted;
    }
  }
  // Both kinds of answer were exercised.
  EXPECT_GT(adjusted, 20);
  EXPECT_GT(refused, 5);
}

}  // namespace
}  // namespace dpnav
