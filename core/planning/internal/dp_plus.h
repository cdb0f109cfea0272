// dp_plus, the refinement behind RefineDpPlus, with its tuning knobs exposed
// for tests and benchmarks. See RefinePlus for the steps.
//
// Pure function over its inputs (per-call scratch only): thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_DP_PLUS_H_
#define DPNAV_CORE_PLANNING_INTERNAL_DP_PLUS_H_

#include <cstdint>

#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/plan_types.h"
#include "core/planning/stop_condition.h"
#include "core/planning/visibility_graph.h"

namespace dpnav::planning_internal {

struct DpPlusTuning {
  // Global step: at most this many corners (those with the smallest
  // |s - q| + |q - g|) and this many segment tests; 0 disables the step.
  int global_corners = 600;
  uint64_t global_checks = 1500;
  uint64_t global_relaxations = 250000;
  double global_weight = 1.0;  // Weighted A* (see CorridorSearch).
  // Budgets when the ellipse held more than global_corners corners (the
  // search is then not exact anyway).
  uint64_t truncated_checks = 1500;
  uint64_t truncated_relaxations = 250000;
  // Local step, around the current path, when the global step had to drop
  // corners: radius in DP cells (DpOptions::cell_size), rounds and tests.
  double local_radius_cells = 4;
  int local_rounds = 1;
  uint64_t local_checks = 300;
  uint64_t local_relaxations = 60000;
};

// Same contract as RefineDpPlus. With `visibility` (the map's prepared
// visibility graph, built from the same map as `checker`), step 2 is the
// exact bounded search over it (dp_vis.h) and step 3 is not needed.
PlanOutcome RefinePlus(const Polyline& initial, const CollisionChecker& checker,
                       const DpOptions& options, const DpPlusTuning& tuning,
                       const StopCondition& stop, Polyline* out, PlanCounters* counters,
                       const VisibilityGraph* visibility = nullptr, bool* exact = nullptr);

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_DP_PLUS_H_
