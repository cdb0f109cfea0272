// An independent checker of fleet solutions (core/fleet/fleet.h), written
// apart from the planner: every robot's polyline is valid on the map grown
// by its radius (by the brute-force validator of brute_force.h), starts at
// its start at t = 0, ends at its goal (where it then stays for ever), has
// non-decreasing times and no segment faster than its speed; and for every
// pair of robots and every pair of their segments that overlap in time
// (the stays at the goals included), the least distance of the two linear
// motions, in closed form, is at least r_i + r_j - 1e-9.
//
// Pure functions: thread-safe.
#ifndef DPNAV_TESTS_TESTING_FLEET_CHECKER_H_
#define DPNAV_TESTS_TESTING_FLEET_CHECKER_H_

#include <vector>

#include "absl/status/status.h"
#include "core/fleet/fleet.h"
#include "core/planning/map.h"

namespace dpnav::testing {

struct CheckedRobot {
  Vec2 start{0, 0};
  Vec2 goal{0, 0};
  double radius = 0;
  double speed = 1;
};

// OK, or FAILED_PRECONDITION naming the first robot (or pair) and the rule
// it breaks. `paths[k]` is robot k's timed path.
absl::Status CheckFleet(const Map& map, const std::vector<CheckedRobot>& robots,
                        const std::vector<TimedPath>& paths);

// The least distance over [0, dt] between two points starting at a and b
// with velocities u and w (closed form); exposed for its own test.
double LeastDistanceOfLinearMotions(const Vec2& a, const Vec2& u, const Vec2& b, const Vec2& w,
                                    double dt);

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_FLEET_CHECKER_H_
