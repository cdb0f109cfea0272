// The paths of a picture (core/render.h): the skeleton path, the paths of the
// chosen planners and the DP iterations between them, planned on a prepared
// map. Used by `dpnav render` and scripts/make-figures.sh. Thread-safe (pure
// functions over an immutable PreparedMap).
#ifndef DPNAV_CORE_RENDER_RENDER_PLAN_H_
#define DPNAV_CORE_RENDER_RENDER_PLAN_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/collision.h"
#include "core/planning/plan_types.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "core/render/render.h"

namespace dpnav {

// The paper's DP iterations (RefineDp) from `initial`: element k is the path
// after k + 1 iterations, i.e. RefineDp with max_iterations = k + 1, until
// the path stops changing. When more than `max_drawn` iterations change the
// path, `max_drawn` of them are picked evenly (always including the last).
// `options` must be resolved (ResolveDpOptions). Consecutive equal paths are
// dropped. DEADLINE_EXCEEDED / CANCELLED when `stop` fires.
absl::StatusOr<std::vector<Polyline>> DpIterations(const Polyline& initial,
                                                   const CollisionChecker& checker,
                                                   const DpOptions& options, int max_drawn,
                                                   const StopCondition& stop = {});

struct PictureRequest {
  Vec2 start{0, 0};
  Vec2 goal{0, 0};
  // Planners whose paths are drawn after the skeleton path (which is always
  // drawn first, dashed, as the initial path); kSkeleton here is ignored.
  std::vector<PlannerKind> planners = {PlannerKind::kDp, PlannerKind::kDpPlus};
  DpOptions dp;             // Unresolved: zeros are the planners' defaults.
  bool iterations = false;  // Also the DP iterations from the skeleton path.
  int max_iterations_drawn = 40;
  std::string units;  // For the notes.
  // At most one non-zero: the planners' paths (not the skeleton path) are
  // planned keeping this clearance (PlanWithClearance on the map grown by
  // min_clearance, prepared once; PlanWithClearanceWeight), their fallback
  // passages drawn under them.
  double min_clearance = 0;
  double clearance_weight = 0;
};

// What a clearance-planned path got (PictureRequest::min_clearance or
// clearance_weight): the clearance asked for and the passages narrower.
struct PictureClearance {
  double target = 0;
  std::vector<ClearancePassage> fallbacks;
};

struct PicturePaths {
  std::vector<RenderPath> paths;
  std::vector<NarrowStretch> narrow;  // The drawn paths' fallback passages.
  std::vector<Polyline> iterations;
  std::vector<std::string> notes;   // Failed planners, DP settings.
  std::vector<PlanResult> results;  // Skeleton first, then one per planner.
  // With a clearance asked for: one per result (the skeleton's empty).
  std::vector<PictureClearance> clearance;
};

// The colour dpnav's pictures use for a planner.
std::string PlannerColor(PlannerKind kind);

// Plans with Plan() for each planner (with the clearance, when asked). A
// planner that finds no path adds a note and no path; INVALID_ARGUMENT for
// bad DP options or clearance fields.
absl::StatusOr<PicturePaths> PlanPicturePaths(const PreparedMap& map, const PictureRequest& request,
                                              const StopCondition& stop = {});

}  // namespace dpnav

#endif  // DPNAV_CORE_RENDER_RENDER_PLAN_H_
