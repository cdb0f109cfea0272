// PlanFleet: conflict-free timed paths for many disc robots on one map.
//
// Robots are discs (radius r_i) moving along polylines at constant speed (at
// most v_i) and able to wait at waypoints. A timed path is a list of (x, y, t)
// with t non-decreasing, starting at the robot's start at t = 0 and ending at
// its goal, where the robot then stays forever. A solution is valid when every
// polyline is free on the map grown by r_i (core/planning/collision.h), no
// segment is faster than v_i, and no two robots are ever (continuous time)
// closer than r_i + r_j.
//
// The algorithm is prioritized planning (Erdmann & Lozano-Perez 1987; Silver
// 2005) with continuous-time, any-angle safe-interval path planning (SIPP,
// Phillips & Likhachev, ICRA 2011; its any-angle continuous form as in PSIPP,
// Kasaura et al., RA-L 2022): robots are planned one by one in a priority
// order, each around the timed paths of those before it, over a roadmap of
// the map grown by its radius (the corner visibility graph plus every
// robot's start and goal). It is anytime: after a first solution it tries
// other orders until the stop condition fires and keeps the least sum of
// arrival times. Details in core/fleet/README.md.
//
// PlanFleet is a pure function of its arguments (plus the clock); it is
// thread-safe, and runs on the calling thread.
#ifndef DPNAV_CORE_FLEET_FLEET_H_
#define DPNAV_CORE_FLEET_FLEET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "absl/types/span.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

struct FleetRobot {
  int64_t id = 0;
  Vec2 start{0, 0};
  Vec2 goal{0, 0};
  double radius = 0;  // World units, >= 0.
  double speed = 1;   // World units per second, > 0.
};

struct TimedPoint {
  Vec2 p{0, 0};
  double t = 0;
};
using TimedPath = std::vector<TimedPoint>;

enum class RobotOutcome {
  kOk,
  kInvalidArgument,  // Radius, speed or coordinates not finite / out of range.
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartOccupied,  // Not free on the map grown by the robot's radius.
  kGoalOccupied,
  kNoPath,  // No path even alone on the map.
  // Every priority order tried left this robot without a conflict-free path
  // (another robot blocks it for ever, or the search ran out of work).
  kNoConflictFreePath,
  kNotPlanned,  // An earlier robot of the best order failed first.
  kDeadlineExceeded,
  kCancelled,
};

// "OK", "INVALID_ARGUMENT", ... (the names the CLI prints).
absl::string_view RobotOutcomeName(RobotOutcome outcome);

struct RobotPlan {
  int64_t id = 0;
  RobotOutcome outcome = RobotOutcome::kNotPlanned;
  std::string message;
  TimedPath path;      // Empty unless kOk.
  double arrival = 0;  // The last point's time (kOk).
};

struct FleetOptions {
  // Priority orders to try at most (the first included); 0 = until `stop`.
  int max_orders = 0;
  uint64_t seed = 1;  // Of the random restarts.
  // The first order: the robots as given (true), or the longest single-robot
  // travel time first (false, the default).
  bool given_order_first = false;
  // Per robot and order, SIPP expansions at most (0 = unlimited): a robot
  // that would need more fails in that order, so one hopeless robot cannot
  // take the whole time limit.
  int64_t max_expansions_per_robot = 2000000;
  // Spacing of the roadmap's lattice of waiting places: 0 = the grid's cell
  // (cell centres) on grids, 1/128 of the longer side on rectangle worlds;
  // < 0 = no lattice (corners, starts and goals only).
  double lattice_spacing = 0;
};

// Limits (documented in core/fleet/README.md).
inline constexpr size_t kMaxFleetRobots = 10000;

struct FleetResult {
  // True when every robot has a path (robots[k].outcome == kOk for all k).
  bool solved = false;
  std::vector<RobotPlan> robots;  // In the order given.
  int solved_robots = 0;
  double sum_of_costs = 0;  // Sum of the arrivals of the robots with paths.
  double makespan = 0;      // The latest arrival.
  // Wall times: building the roadmaps (included in the others), the first
  // full solution (-1 when none), everything.
  double roadmap_ms = 0;
  double first_solution_ms = -1;
  double total_ms = 0;
  int orders_tried = 0;
  int improvements = 0;  // Full solutions better than the one before.
  std::string message;
};

// Plans every robot on `map` (the map as given; it is grown by each robot's
// radius here). Never throws; every problem is a per-robot outcome. Stops
// when `stop` fires, answering the best solution found by then.
FleetResult PlanFleet(const Map& map, absl::Span<const FleetRobot> robots,
                      const FleetOptions& options, const StopCondition& stop);

}  // namespace dpnav

#endif  // DPNAV_CORE_FLEET_FLEET_H_
