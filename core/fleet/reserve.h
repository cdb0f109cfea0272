// PlanAroundReserved: one robot planned around timed paths already reserved
// on the map (what a fleet manager's reservations are), with the roadmap and
// the continuous-time safe-interval search PlanFleet uses (fleet.h), so that
// robots planned one call at a time compose into a conflict-free fleet.
//
// Every reserved robot follows its timed path and then stays at its last
// point for ever (until its reservation is ended by the caller); the new robot
// departs from its start at `depart` (it is there from then on), and ends at
// its goal, where it then stays too. Times are on one clock, any origin (the
// server uses unix seconds).
//
// A pure function of its arguments (plus the clock): thread-safe, and runs on
// the calling thread.
#ifndef DPNAV_CORE_FLEET_RESERVE_H_
#define DPNAV_CORE_FLEET_RESERVE_H_

#include <string>

#include "absl/types/span.h"
#include "core/fleet/fleet.h"
#include "core/planning/map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

struct ReservedPath {
  TimedPath path;  // Times non-decreasing; may start before `depart`.
  double radius = 0;
};

struct AroundReservedResult {
  RobotOutcome outcome = RobotOutcome::kNotPlanned;
  std::string message;
  // From (start, depart) to (goal, arrival), on the reservations' clock.
  TimedPath path;
  double arrival = 0;
};

// kOk with the earliest-arriving path the roadmap gives, kNoConflictFreePath
// when the reserved robots block every way (for ever, or beyond the search's
// expansion limit), or the robot's own outcome (bad input, start/goal outside
// or occupied, no path even alone, stop). Only options.lattice_spacing and
// options.max_expansions_per_robot are used. A reserved path with a point or
// time that is not finite, or times that decrease, makes it kInvalidArgument.
AroundReservedResult PlanAroundReserved(const Map& map, const FleetRobot& robot, double depart,
                                        absl::Span<const ReservedPath> reserved,
                                        const FleetOptions& options, const StopCondition& stop);

}  // namespace dpnav

#endif  // DPNAV_CORE_FLEET_RESERVE_H_
