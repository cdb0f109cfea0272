// The timed paths already planned (a reservation table of timed segments,
// indexed by space) and one robot's continuous-time safe-interval search
// around them.
//
// Thread-compatible: one table and one search per thread.
#ifndef DPNAV_CORE_FLEET_INTERNAL_SIPP_H_
#define DPNAV_CORE_FLEET_INTERNAL_SIPP_H_

#include <cstdint>
#include <vector>

#include "core/fleet/fleet.h"
#include "core/fleet/internal/motion.h"
#include "core/fleet/internal/roadmap.h"
#include "core/planning/stop_condition.h"

namespace dpnav::fleet_internal {

// Clearances are planned this much wider than r_i + r_j, so that rounding in
// the closed forms never lets two robots come closer than r_i + r_j.
inline constexpr double kClearanceMargin = 1e-7;

struct Interval {
  double lo = 0;
  double hi = kForever;
};

class ReservationTable {
 public:
  // `bounds`: the map's extent; `max_radius`: the largest robot radius.
  ReservationTable(const Box& bounds, double max_radius);

  void Clear();
  // Adds a robot's timed path and its stay at the last point for ever.
  void Add(int robot, const TimedPath& path, double radius);

  // The closed time intervals in [0, kForever] in which a disc of `radius`
  // resting at v is at least the clearance away from every reserved robot.
  std::vector<Interval> SafeIntervals(const Vec2& v, double radius);
  // The earliest departure s in [s_min, s_max] for a move p -> q of duration
  // `dur` that keeps the clearance; kForever when there is none. Each blocking
  // segment is skipped to the end of its conflict (the set of blocked
  // departures against one linear motion is an interval).
  double EarliestDeparture(const Vec2& p, const Vec2& q, double dur, double radius, double s_min,
                           double s_max);
  // The same in two steps, so that one move tried for several arrival
  // intervals looks the segments up once: the reserved segments near p-q
  // that may meet a departure in [s_min, s_max], then the earliest departure
  // among them for a window inside that one.
  void NearMove(const Vec2& p, const Vec2& q, double dur, double s_min, double s_max,
                std::vector<int>* near);
  double EarliestDepartureAmong(const std::vector<int>& near, const Vec2& p, const Vec2& q,
                                double dur, double radius, double s_min, double s_max) const;

 private:
  // Calls f(segment index) for every reserved segment that may come within
  // the clearance of the segment p-q (once each).
  template <typename F>
  void ForNear(const Vec2& p, const Vec2& q, F&& f);
  void CellsAlong(const Vec2& p, const Vec2& q, int grow, std::vector<int>* cells);

  Box bounds_;
  double cell_ = 1;
  int grow_ = 1;
  std::vector<uint32_t> cell_stamp_;
  uint32_t cell_epoch_ = 0;
  int nx_ = 1, ny_ = 1;
  std::vector<TimedSegment> segments_;
  std::vector<std::vector<int>> cells_;
  std::vector<int> touched_cells_;
  std::vector<uint32_t> stamp_;
  uint32_t epoch_ = 0;
  std::vector<int> scratch_cells_;
};

struct RobotSearch {
  int start = 0;
  int goal = 0;
  double radius = 0;
  double speed = 1;
  const std::vector<double>* to_goal = nullptr;  // Roadmap distances to the goal.
  int64_t max_expansions = 0;                    // 0 = unlimited.
};

enum class SearchResult { kFound, kNoPath, kExhausted, kStopped };

// Earliest arrival at the goal (to stay there for ever) by A* over (node,
// safe interval) states with waits; the path's points are roadmap nodes.
SearchResult SearchRobot(const Roadmap& roadmap, const RobotSearch& search, ReservationTable& table,
                         const StopCondition& stop, TimedPath* path);

}  // namespace dpnav::fleet_internal

#endif  // DPNAV_CORE_FLEET_INTERNAL_SIPP_H_
