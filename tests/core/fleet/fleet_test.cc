// PlanFleet on small maps, every solution checked by the independent
// continuous-time checker (tests/testing/fleet_checker.h).
#include "core/fleet/fleet.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "tests/testing/brute_force.h"
#include "tests/testing/fleet_checker.h"

namespace dpnav {
namespace {

using testing::CheckedRobot;
using testing::CheckFleet;

constexpr double kRadius = 0.35;  // Below 1/2: one-cell corridors stay open.

// Row j of `rows` is grid row j (y from j to j + 1); '@' blocked.
OccupancyGrid Grid(const std::vector<std::string>& rows) {
  OccupancyGrid g;
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  for (const std::string& row : rows) {
    for (char c : row) g.blocked.push_back(c == '@' ? 1 : 0);
  }
  return g;
}

Vec2 Centre(int i, int j) { return Vec2(i + 0.5, j + 0.5); }

FleetRobot Robot(int64_t id, Vec2 start, Vec2 goal) {
  return FleetRobot{id, start, goal, kRadius, 1.0};
}

// The checker's verdict on the robots that have paths.
absl::Status Check(const Map& map, const std::vector<FleetRobot>& robots, const FleetResult& r) {
  std::vector<CheckedRobot> checked;
  std::vector<TimedPath> paths;
  for (size_t k = 0; k < robots.size(); ++k) {
    if (r.robots[k].outcome != RobotOutcome::kOk) continue;
    checked.push_back({robots[k].start, robots[k].goal, robots[k].radius, robots[k].speed});
    paths.push_back(r.robots[k].path);
  }
  return CheckFleet(map, checked, paths);
}

bool HasWait(const TimedPath& p) {
  for (size_t k = 1; k < p.size(); ++k) {
    if (p[k].p == p[k - 1].p && p[k].t > p[k - 1].t) return true;
  }
  return false;
}

FleetOptions Bounded(int orders) {
  FleetOptions o;
  o.max_orders = orders;
  return o;
}

TEST(LeastDistanceOfLinearMotions, AgreesWithDenseSampling) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 a(u(rng), u(rng)), va(u(rng), u(rng)), b(u(rng), u(rng)), vb(u(rng), u(rng));
    const double dt = std::abs(u(rng)) + 0.1;
    const double closed = testing::LeastDistanceOfLinearMotions(a, va, b, vb, dt);
    double sampled = 1e300;
    for (int k = 0; k <= 20000; ++k) {
      const double s = dt * k / 20000;
      sampled = std::min(sampled, ((a + va * s) - (b + vb * s)).norm());
    }
    EXPECT_LE(closed, sampled + 1e-12);
    // Between two samples the distance falls by at most |va - vb| * step / 2.
    EXPECT_GE(closed, sampled - (va - vb).norm() * dt / 20000 / 2 - 1e-12);
  }
  // Head-on along a line: they meet.
  EXPECT_NEAR(testing::LeastDistanceOfLinearMotions({0, 0}, {1, 0}, {10, 0}, {-1, 0}, 10), 0,
              1e-12);
}

TEST(CheckFleet, RejectsACollisionBetweenSamples) {
  // Two robots cross the centre of an empty map at t = 5; sampling at whole
  // seconds would see them no closer than 1.4 apart at t = 4 and 6.
  const OccupancyGrid g = Grid(std::vector<std::string>(12, std::string(12, '.')));
  std::vector<CheckedRobot> robots = {{{1, 6}, {11, 6}, 0.35, 1}, {{6, 1}, {6, 11}, 0.35, 1}};
  std::vector<TimedPath> paths = {{{{1, 6}, 0}, {{11, 6}, 10}}, {{{6, 1}, 0}, {{6, 11}, 10}}};
  EXPECT_FALSE(CheckFleet(g, robots, paths).ok());
  // Delayed by one second, the second is 1 * sqrt(2) / 2 > 0.7 away at its closest.
  paths[1] = {{{6, 1}, 0}, {{6, 1}, 1}, {{6, 11}, 11}};
  EXPECT_TRUE(CheckFleet(g, robots, paths).ok()) << CheckFleet(g, robots, paths);
  // Too fast.
  paths[1] = {{{6, 1}, 0}, {{6, 1}, 6}, {{6, 11}, 11}};
  EXPECT_FALSE(CheckFleet(g, robots, paths).ok());
}

TEST(PlanFleet, OneRobotTakesTheShortestPath) {
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    testing::RandomGridOptions go;
    go.min_size = 6;
    go.max_size = 12;
    go.max_density = 0.2;
    const OccupancyGrid g = testing::RandomGrid(seed, go);
    auto grown = InflateMap(g, kRadius);
    ASSERT_TRUE(grown.ok());
    testing::BruteShortestPaths brute(*grown);
    std::mt19937_64 rng(seed);
    std::vector<Vec2> free;
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        if (!g.Blocked(i, j)) free.push_back(Centre(i, j));
      }
    }
    if (free.size() < 2) continue;
    std::uniform_int_distribution<size_t> pick(0, free.size() - 1);
    const Vec2 s = free[pick(rng)], t = free[pick(rng)];
    const double len = brute.Length(s, t);
    const FleetResult r = PlanFleet(g, {Robot(1, s, t)}, Bounded(1), {});
    SCOPED_TRACE(seed);
    if (len < 0) {
      EXPECT_EQ(r.robots[0].outcome, RobotOutcome::kNoPath);
      continue;
    }
    ASSERT_EQ(r.robots[0].outcome, RobotOutcome::kOk) << r.robots[0].message;
    EXPECT_NEAR(r.robots[0].arrival, len, 1e-6);
    EXPECT_TRUE(Check(g, {Robot(1, s, t)}, r).ok()) << Check(g, {Robot(1, s, t)}, r);
  }
}

TEST(PlanFleet, HeadOnSwapInACorridorUsesTheBay) {
  // The bay is near robot 2's start: whoever goes first, the other can
  // reach it in time (a prioritized planner plans the first robot as if
  // alone).
  const OccupancyGrid g = Grid({
      "@@@@@@@@@@@",
      "@.........@",
      "@@@@@@@.@@@",
      "@@@@@@@@@@@",
  });
  const std::vector<FleetRobot> robots = {Robot(1, Centre(1, 1), Centre(9, 1)),
                                          Robot(2, Centre(9, 1), Centre(1, 1))};
  const FleetResult r = PlanFleet(g, robots, Bounded(4), {});
  ASSERT_TRUE(r.solved) << r.robots[0].message << " / " << r.robots[1].message;
  EXPECT_TRUE(Check(g, robots, r).ok()) << Check(g, robots, r);
  // One of them stepped into the bay (y > 2) to let the other pass.
  bool bay = false;
  for (const RobotPlan& p : r.robots) {
    for (const TimedPoint& q : p.path) bay = bay || q.p.y() > 2;
  }
  EXPECT_TRUE(bay);
  EXPECT_GT(r.sum_of_costs, 16 + 1);
}

TEST(PlanFleet, HeadOnSwapWithoutABayIsReportedInfeasible) {
  const OccupancyGrid g = Grid({
      "@@@@@@@@@@@",
      "@.........@",
      "@@@@@@@@@@@",
  });
  const std::vector<FleetRobot> robots = {Robot(1, Centre(1, 1), Centre(9, 1)),
                                          Robot(2, Centre(9, 1), Centre(1, 1))};
  const FleetResult r = PlanFleet(g, robots, FleetOptions{}, {});
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.orders_tried, 2);  // Both orders, then it stops by itself.
  int no_path = 0;
  for (const RobotPlan& p : r.robots) no_path += p.outcome == RobotOutcome::kNoConflictFreePath;
  EXPECT_EQ(no_path, 1);
  EXPECT_TRUE(Check(g, robots, r).ok());
}

TEST(PlanFleet, CrossingAtAJunctionMakesOneWait) {
  // A plus of one-cell corridors; both robots reach the centre at t = 5.
  std::vector<std::string> rows(11, "@@@@@.@@@@@");
  rows[5] = "...........";
  const OccupancyGrid g = Grid(rows);
  const std::vector<FleetRobot> robots = {Robot(1, Centre(0, 5), Centre(10, 5)),
                                          Robot(2, Centre(5, 0), Centre(5, 10))};
  const FleetResult r = PlanFleet(g, robots, Bounded(2), {});
  ASSERT_TRUE(r.solved);
  EXPECT_TRUE(Check(g, robots, r).ok()) << Check(g, robots, r);
  EXPECT_TRUE(HasWait(r.robots[0].path) || HasWait(r.robots[1].path));
  EXPECT_GT(r.sum_of_costs, 20 + 0.5);
  EXPECT_LT(r.makespan, 10 + 2);  // The wait is short, not a detour.
}

TEST(PlanFleet, AGoalOnAnotherRobotsRouteNeedsTheRightOrder) {
  // Robot 1 parks at the junction of a side corridor with the main one,
  // which robot 2 must cross later: planned first (given order), robot 1
  // blocks robot 2 for ever, so the planner must put robot 2 first and make
  // robot 1 wait in its side corridor.
  std::vector<std::string> rows(5, "@@@@@@@@@@.@@@@@");
  rows[0] = "@@@@@@@@@@@@@@@@";
  rows[1] = "@..............@";
  const OccupancyGrid g = Grid(rows);
  const std::vector<FleetRobot> robots = {Robot(1, Centre(10, 4), Centre(10, 1)),
                                          Robot(2, Centre(1, 1), Centre(14, 1))};
  FleetOptions o = Bounded(2);
  o.given_order_first = true;
  const FleetResult r = PlanFleet(g, robots, o, {});
  ASSERT_TRUE(r.solved);
  EXPECT_EQ(r.orders_tried, 2);
  EXPECT_TRUE(Check(g, robots, r).ok()) << Check(g, robots, r);
  EXPECT_GT(r.robots[0].arrival, 9.0);  // Robot 2 passes x = 10.5 at t = 9.5.
  EXPECT_NEAR(r.robots[1].arrival, 13, 1e-6);
}

TEST(PlanFleet, ARobotParkedOnTheOnlyWayIsAvoidedOrWaitedFor) {
  // Robot 1 stays at its start, which is on robot 2's only way: robot 2
  // cannot pass, whatever the order.
  const OccupancyGrid g = Grid({
      "@@@@@@@@@@@",
      "@.........@",
      "@@@@@@@@@@@",
  });
  const std::vector<FleetRobot> robots = {Robot(1, Centre(5, 1), Centre(5, 1)),
                                          Robot(2, Centre(1, 1), Centre(9, 1))};
  const FleetResult r = PlanFleet(g, robots, FleetOptions{}, {});
  EXPECT_FALSE(r.solved);
  EXPECT_TRUE(Check(g, robots, r).ok());
  // With a bay beside it, robot 1 steps aside and comes back.
  const OccupancyGrid bay = Grid({
      "@@@@@@@@@@@",
      "@.........@",
      "@@@@@.@@@@@",
      "@@@@@@@@@@@",
  });
  const FleetResult ok = PlanFleet(bay, robots, FleetOptions{}, {});
  ASSERT_TRUE(ok.solved);
  EXPECT_TRUE(Check(bay, robots, ok).ok()) << Check(bay, robots, ok);
  EXPECT_GT(ok.robots[0].arrival, 0);
}

TEST(PlanFleet, RandomSmallFleetsAreValid) {
  int solved = 0, instances = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    testing::RandomGridOptions go;
    go.min_size = 8;
    go.max_size = 14;
    go.max_density = 0.15;
    go.max_blobs = 2;
    const OccupancyGrid g = testing::RandomGrid(seed, go);
    std::vector<Vec2> free;
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        if (!g.Blocked(i, j)) free.push_back(Centre(i, j));
      }
    }
    std::mt19937_64 rng(seed);
    const int n = 3 + static_cast<int>(seed % 6);
    if (free.size() < static_cast<size_t>(2 * n)) continue;
    std::shuffle(free.begin(), free.end(), rng);
    std::vector<Vec2> goals(free.begin() + n, free.begin() + 2 * n);
    std::shuffle(goals.begin(), goals.end(), rng);
    std::vector<FleetRobot> robots;
    for (int k = 0; k < n; ++k) robots.push_back(Robot(k, free[k], goals[k]));
    const FleetResult r = PlanFleet(g, robots, Bounded(10), {});
    SCOPED_TRACE(seed);
    ++instances;
    solved += r.solved;
    EXPECT_TRUE(Check(g, robots, r).ok()) << Check(g, robots, r);
    double sum = 0;
    for (const RobotPlan& p : r.robots) sum += p.outcome == RobotOutcome::kOk ? p.arrival : 0;
    EXPECT_NEAR(sum, r.sum_of_costs, 1e-9);
  }
  EXPECT_GT(instances, 20);
  EXPECT_GE(solved, instances * 3 / 4) << solved << " of " << instances;
}

TEST(PlanFleet, AnExpiredDeadlineAnswersAtOnce) {
  const OccupancyGrid g = Grid(std::vector<std::string>(12, std::string(12, '.')));
  const std::vector<FleetRobot> robots = {Robot(1, Centre(1, 1), Centre(9, 9))};
  const FleetResult r = PlanFleet(g, robots, {}, StopCondition(absl::Now() - absl::Seconds(1), {}));
  EXPECT_FALSE(r.solved);
  EXPECT_EQ(r.robots[0].outcome, RobotOutcome::kDeadlineExceeded);
}

TEST(PlanFleet, BadRobotsGetTheirOwnOutcome) {
  const OccupancyGrid g = Grid({"....", "..@.", "...."});
  std::vector<FleetRobot> robots = {
      Robot(1, Centre(0, 0), Centre(3, 2)), Robot(2, Centre(2, 1), Centre(0, 2)),
      Robot(3, Vec2(-5, 0), Centre(0, 2)), Robot(4, Centre(3, 0), Centre(3, 0))};
  robots[3].speed = 0;
  const FleetResult r = PlanFleet(g, robots, Bounded(3), {});
  EXPECT_EQ(r.robots[0].outcome, RobotOutcome::kOk);
  EXPECT_EQ(r.robots[1].outcome, RobotOutcome::kStartOccupied);
  EXPECT_EQ(r.robots[2].outcome, RobotOutcome::kStartOutsideMap);
  EXPECT_EQ(r.robots[3].outcome, RobotOutcome::kInvalidArgument);
  EXPECT_FALSE(r.solved);
}

}  // namespace
}  // namespace dpnav
