// Tours: a path from a start through an ordered list of waypoints to a goal,
// each waypoint with an allowed deviation (none, a disc or an axis-aligned
// ellipse; the VDA 5050 order's node with its allowed deviation). The whole
// tour is optimised at once: the pass-through point of every deviation region
// is chosen with all the others, not leg by leg.
//
// PlanTour is a pure function of its arguments: thread-safe, many threads may
// plan tours on one PreparedMap at once.
#ifndef DPNAV_CORE_PLANNING_TOUR_H_
#define DPNAV_CORE_PLANNING_TOUR_H_

#include <string>
#include <vector>

#include "core/planning/geometry.h"
#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

// A closed axis-aligned ellipse |(p - centre) / (rx, ry)| <= 1; rx = ry = 0 is
// the centre point itself, rx = ry a disc. Both semi-axes are 0 or both > 0.
struct DeviationRegion {
  Vec2 centre{0, 0};
  double rx = 0;
  double ry = 0;

  bool IsPoint() const { return rx == 0 && ry == 0; }
};

// The most waypoints one tour may hold (the server's limit too).
inline constexpr size_t kMaxTourWaypoints = 256;

struct TourRequest {
  Vec2 start{0, 0};
  std::vector<DeviationRegion> waypoints;
  // The goal and its allowed deviation: the path ends at the first point of
  // the goal region it reaches (rx = ry = 0: exactly at the goal).
  DeviationRegion goal;
  // dp_plus and visibility: the exact joint search (see tour.cc). skeleton
  // and dp: each leg planned by that planner between the free points of the
  // regions nearest their centres (the stitched baseline).
  PlannerKind planner = PlannerKind::kDpPlus;
};

struct TourResult {
  PlanOutcome outcome = PlanOutcome::kNoPath;
  std::string message;
  // Start to goal; when a waypoint cannot be reached, start to the
  // pass-through point of the last one reached (NO_PATH).
  Polyline path;
  double length = 0;
  // Waypoints passed in order (0 .. waypoints.size()); the goal is not
  // counted. On OK it is waypoints.size().
  int reached = 0;
  // Per reached waypoint (and the goal, when reached, last): the point of the
  // path inside its region where it is passed.
  std::vector<Vec2> pass_points;
  double total_us = 0;
  // The joint search was unavailable (no corner graph for the map) and the
  // stitched baseline answered instead.
  bool stitched = false;
  PlanCounters counters;

  bool ok() const { return outcome == PlanOutcome::kOk; }
};

// INVALID_ARGUMENT for non-finite input, a negative or half-zero deviation or
// more than kMaxTourWaypoints waypoints; START_OUTSIDE_MAP / START_OCCUPIED
// for the start; NO_PATH (with `reached` and the partial path) when a region
// cannot be reached; DEADLINE_EXCEEDED / CANCELLED from `stop`;
// PLANNER_UNAVAILABLE when the map's corner graph is over its limits.
TourResult PlanTour(const PreparedMap& map, const TourRequest& request,
                    const StopCondition& stop = {});

// How many of `regions` the polyline passes in order (each at a point at or
// after the previous one's), testing each segment against each ellipse in
// closed form with a relative slack of 1e-9.
int RegionsPassedInOrder(const Polyline& path, const std::vector<DeviationRegion>& regions,
                         std::vector<Vec2>* pass_points = nullptr);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_TOUR_H_
