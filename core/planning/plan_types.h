// Requests, results and typed outcomes of planning; shared by every planner.
// Plain values: thread-compatible.
#ifndef DPNAV_CORE_PLANNING_PLAN_TYPES_H_
#define DPNAV_CORE_PLANNING_PLAN_TYPES_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/geometry.h"

namespace dpnav {

enum class PlanOutcome {
  kOk,
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartOccupied,
  kGoalOccupied,
  kNoPath,
  kDeadlineExceeded,
  kCancelled,
  kInvalidArgument,
  // The chosen planner cannot run on this map: the structure it searches
  // cannot be built for it (the visibility graph over its node or edge
  // limit). Not an answer about the path; another planner may well run.
  kPlannerUnavailable,
};

// "OK", "START_OUTSIDE_MAP", ... (the names used by the CLI and the proto).
absl::string_view PlanOutcomeName(PlanOutcome outcome);

enum class PlannerKind { kDpPlus, kDp, kSkeleton, kVisibility };

// "dp_plus", "dp", "skeleton", "visibility" (core/planning/planner_registry.h
// holds the table these read).
absl::string_view PlannerKindName(PlannerKind kind);
absl::StatusOr<PlannerKind> ParsePlannerKind(absl::string_view name);

// Parameters of the DP refinement (paper III.2). Zero means "the planner's
// default": the paper's W = 3 and c = 100 mm scaled to the map (see planner.cc).
struct DpOptions {
  int window = 0;        // W of the W x W candidate grid (odd, 1..kMaxWindow).
  double cell_size = 0;  // c, in world units.
  int max_iterations = 0;
  double tolerance = 0;  // Stop when an iteration improves less than this.
};
inline constexpr int kMaxWindow = 15;
inline constexpr int kMaxDpIterations = 10000;

struct PlanRequest {
  Vec2 start{0, 0};
  Vec2 goal{0, 0};
  PlannerKind planner = PlannerKind::kDpPlus;
  DpOptions dp;
  // When the goal is occupied, outside the map or unreachable, go to the
  // nearest reachable free point within this distance instead: its distance
  // to the goal is the least possible to within 1e-6 of the map's longer
  // side (reachability as the skeleton planner, with the exact visibility
  // graph behind it on rectangle worlds, finds it). 0 disables.
  double goal_tolerance = 0;
};

struct PlanCounters {
  uint64_t graph_vertices = 0;
  uint64_t graph_arcs = 0;
  uint64_t expanded_nodes = 0;
  uint64_t dp_iterations = 0;
  uint64_t collision_checks = 0;
};

struct PlanResult {
  PlanOutcome outcome = PlanOutcome::kNoPath;
  std::string message;
  Polyline path;  // Start to goal, world coordinates.
  double length = 0;
  double initial_length = 0;  // The skeleton path before refinement.
  bool goal_adjusted = false;
  // The skeleton had no path (a passage narrower than the raster) and the
  // exact visibility graph supplied the initial path.
  bool visibility_fallback = false;
  // The path was proven the exact shortest one (the visibility planner;
  // dp_plus when it refined over the map's corner graph, or went straight).
  // False says only that no proof was made.
  bool exact = false;
  Vec2 goal_used{0, 0};
  double search_us = 0;  // Graph search (skeleton or visibility).
  double refine_us = 0;  // DP refinement.
  double total_us = 0;
  PlanCounters counters;

  bool ok() const { return outcome == PlanOutcome::kOk; }
};

// The absl::Status a caller that wants one should see for an outcome.
absl::Status OutcomeToStatus(PlanOutcome outcome, absl::string_view message);

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PLAN_TYPES_H_
