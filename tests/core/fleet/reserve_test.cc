// PlanAroundReserved: a robot planned around reserved timed paths, checked
// with the reserved robots by the independent fleet checker
// (tests/testing/fleet_checker.h).
#include "core/fleet/reserve.h"

#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/testing/fleet_checker.h"

namespace dpnav {
namespace {

using testing::CheckedRobot;
using testing::CheckFleet;

constexpr double kRadius = 0.35;

OccupancyGrid Grid(const std::vector<std::string>& rows) {
  OccupancyGrid g;
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  for (const std::string& row : rows) {
    for (char c : row) g.blocked.push_back(c == '@' ? 1 : 0);
  }
  return g;
}

// A corridor with a bay below x = 7.
OccupancyGrid Bay() { return Grid({"@@@@@@@@@@@", "@.........@", "@@@@@@@.@@@", "@@@@@@@@@@@"}); }

Vec2 Centre(int i, int j) { return Vec2(i + 0.5, j + 0.5); }

FleetRobot Robot(int64_t id, Vec2 start, Vec2 goal) { return {id, start, goal, kRadius, 1.0}; }

// The path shifted by `dt` seconds.
TimedPath Shifted(TimedPath p, double dt) {
  for (TimedPoint& q : p) q.t += dt;
  return p;
}

TEST(PlanAroundReserved, AloneItIsTheStraightCorridor) {
  const OccupancyGrid g = Bay();
  const AroundReservedResult r =
      PlanAroundReserved(g, Robot(1, Centre(1, 1), Centre(9, 1)), 0, {}, {}, {});
  ASSERT_EQ(r.outcome, RobotOutcome::kOk) << r.message;
  EXPECT_NEAR(r.arrival, 8, 1e-9);  // 8 cells at 1 cell/s.
  EXPECT_TRUE(CheckFleet(g, {{Centre(1, 1), Centre(9, 1), kRadius, 1}}, {r.path}).ok());
}

TEST(PlanAroundReserved, TheSecondRobotStepsIntoTheBay) {
  const OccupancyGrid g = Bay();
  const FleetRobot a = Robot(1, Centre(1, 1), Centre(9, 1));
  const FleetRobot b = Robot(2, Centre(9, 1), Centre(1, 1));
  const AroundReservedResult ra = PlanAroundReserved(g, a, 0, {}, {}, {});
  ASSERT_EQ(ra.outcome, RobotOutcome::kOk) << ra.message;
  const std::vector<ReservedPath> reserved = {{ra.path, kRadius}};
  const AroundReservedResult rb = PlanAroundReserved(g, b, 0, reserved, {}, {});
  ASSERT_EQ(rb.outcome, RobotOutcome::kOk) << rb.message;
  bool bay = false;
  for (const TimedPoint& q : rb.path) bay = bay || q.p.y() > 2;
  EXPECT_TRUE(bay);
  const absl::Status verdict = CheckFleet(
      g, {{a.start, a.goal, kRadius, 1}, {b.start, b.goal, kRadius, 1}}, {ra.path, rb.path});
  EXPECT_TRUE(verdict.ok()) << verdict;
}

TEST(PlanAroundReserved, AReservationThatStartedEarlierIsCutAtTheDeparture) {
  // Robot a left 3 s before b's departure; on b's clock a's path starts at
  // -3. Checked on a's clock (b there from 3 s on; before that the checker
  // has b waiting at its start, which a never comes near before 3 s).
  const OccupancyGrid g = Bay();
  const FleetRobot a = Robot(1, Centre(1, 1), Centre(9, 1));
  const FleetRobot b = Robot(2, Centre(9, 1), Centre(1, 1));
  const AroundReservedResult ra = PlanAroundReserved(g, a, 100, {}, {}, {});
  ASSERT_EQ(ra.outcome, RobotOutcome::kOk) << ra.message;
  EXPECT_NEAR(ra.path.front().t, 100, 1e-12);
  const AroundReservedResult rb = PlanAroundReserved(g, b, 103, {{ra.path, kRadius}}, {}, {});
  ASSERT_EQ(rb.outcome, RobotOutcome::kOk) << rb.message;
  EXPECT_NEAR(rb.path.front().t, 103, 1e-12);
  TimedPath b_path = {{b.start, 0}};
  for (const TimedPoint& q : Shifted(rb.path, -100)) b_path.push_back(q);
  const absl::Status verdict =
      CheckFleet(g, {{a.start, a.goal, kRadius, 1}, {b.start, b.goal, kRadius, 1}},
                 {Shifted(ra.path, -100), b_path});
  EXPECT_TRUE(verdict.ok()) << verdict;
}

TEST(PlanAroundReserved, NoWayPastAParkedRobot) {
  const OccupancyGrid g = Grid({"@@@@@@@@@@@", "@.........@", "@@@@@@@@@@@"});
  // A robot parked in the middle of the only corridor, for ever.
  const std::vector<ReservedPath> reserved = {{{{Centre(5, 1), 0}}, kRadius}};
  const AroundReservedResult r =
      PlanAroundReserved(g, Robot(2, Centre(1, 1), Centre(9, 1)), 0, reserved, {}, {});
  EXPECT_EQ(r.outcome, RobotOutcome::kNoConflictFreePath) << r.message;
}

TEST(PlanAroundReserved, BadInputIsAnOutcome) {
  const OccupancyGrid g = Bay();
  const FleetRobot b = Robot(2, Centre(9, 1), Centre(1, 1));
  const std::vector<ReservedPath> nan_path = {{{{Vec2(std::nan(""), 1), 0}}, kRadius}};
  EXPECT_EQ(PlanAroundReserved(g, b, 0, nan_path, {}, {}).outcome, RobotOutcome::kInvalidArgument);
  const std::vector<ReservedPath> backwards = {{{{Centre(1, 1), 2}, {Centre(2, 1), 1}}, kRadius}};
  EXPECT_EQ(PlanAroundReserved(g, b, 0, backwards, {}, {}).outcome, RobotOutcome::kInvalidArgument);
  EXPECT_EQ(PlanAroundReserved(g, b, std::nan(""), {}, {}, {}).outcome,
            RobotOutcome::kInvalidArgument);
  EXPECT_EQ(PlanAroundReserved(g, Robot(3, Centre(3, 0), Centre(1, 1)), 0, {}, {}, {}).outcome,
            RobotOutcome::kStartOccupied);
  EXPECT_EQ(PlanAroundReserved(g, Robot(3, Vec2(-5, 1), Centre(1, 1)), 0, {}, {}, {}).outcome,
            RobotOutcome::kStartOutsideMap);
}

}  // namespace
}  // namespace dpnav
