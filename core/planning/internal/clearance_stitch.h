// The stitching behind PlanWithClearance and PlanTourWithClearance: a path on
// the map itself, sampled densely, becomes runs re-planned on the map grown
// by the clearance (where its samples are free there) and fallback passages
// (the rest, kept as they are and reported with their own least clearance).
//
// A Stitcher is one call's state: not shared between threads.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_CLEARANCE_STITCH_H_
#define DPNAV_CORE_PLANNING_INTERNAL_CLEARANCE_STITCH_H_

#include <vector>

#include "absl/status/status.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"

namespace dpnav::planning_internal {

// The outcomes that end the search: the wanted clearance cannot change them.
bool FinalOutcome(PlanOutcome outcome);

// The path's vertices with extra points so that no two are over `step` apart.
Polyline Densify(const Polyline& path, double step);

// The distance between samples for a path of `length` and clearance c: c / 4,
// but at most about 2^16 samples.
double SampleStep(double length, double c);

struct Stitcher {
  const PreparedMap& base;
  const PreparedMap& grown;
  // The legs re-planned on `grown` are planned like this request (its start,
  // goal and tolerance replaced; skeleton becomes dp_plus).
  const PlanRequest& request;
  const StopCondition& stop;
  Polyline path;  // The stitched path so far.
  std::vector<ClearancePassage> fallbacks;

  // Appends `piece` (a path on `base` that starts where `path` ends, or the
  // first piece) stitched: DEADLINE_EXCEEDED / CANCELLED from `stop`.
  absl::Status Stitch(const Polyline& piece, double step);

 private:
  void Fallback(const Polyline& samples, size_t i, size_t j);
  absl::Status Wide(const Polyline& samples, size_t i, size_t j);
};

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_CLEARANCE_STITCH_H_
