#include "core/render/render_plan.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/planning/dp_refiner.h"
#include "core/planning/planner.h"
#include "core/planning/status_macros.h"

namespace dpnav {
namespace {

absl::Status FromOutcome(PlanOutcome outcome) {
  return outcome == PlanOutcome::kCancelled
             ? absl::CancelledError("cancelled while computing DP iterations")
             : absl::DeadlineExceededError("deadline exceeded while computing DP iterations");
}

}  // namespace

std::string PlannerColor(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::kSkeleton:
      return "#e69f00";
    case PlannerKind::kDp:
      return "#0072b2";
    case PlannerKind::kDpPlus:
      return "#d55e00";
    case PlannerKind::kVisibility:
      return "#009e73";
  }
  return "#000000";
}

absl::StatusOr<std::vector<Polyline>> DpIterations(const Polyline& initial,
                                                   const CollisionChecker& checker,
                                                   const DpOptions& options, int max_drawn,
                                                   const StopCondition& stop) {
  if (max_drawn < 1) return absl::InvalidArgumentError("max_drawn must be >= 1");
  // The full run tells how many iterations there are.
  Polyline full;
  PlanCounters counters;
  PlanOutcome outcome = RefineDp(initial, checker, options, stop, &full, &counters);
  if (outcome != PlanOutcome::kOk) return FromOutcome(outcome);
  const int total =
      static_cast<int>(std::min<uint64_t>(counters.dp_iterations, options.max_iterations));
  std::vector<int> ks;
  if (total <= max_drawn) {
    for (int k = 1; k <= total; ++k) ks.push_back(k);
  } else {
    for (int m = 1; m <= max_drawn; ++m) {
      ks.push_back(static_cast<int>((static_cast<int64_t>(m) * total + max_drawn - 1) / max_drawn));
    }
  }
  std::vector<Polyline> out;
  Polyline previous = initial;
  for (int k : ks) {
    DpOptions limited = options;
    limited.max_iterations = k;
    Polyline path;
    outcome = RefineDp(initial, checker, limited, stop, &path, nullptr);
    if (outcome != PlanOutcome::kOk) return FromOutcome(outcome);
    if (path == previous) continue;  // The last sweep (no gain) changes nothing.
    previous = path;
    out.push_back(std::move(path));
  }
  return out;
}

absl::StatusOr<PicturePaths> PlanPicturePaths(const PreparedMap& map, const PictureRequest& request,
                                              const StopCondition& stop) {
  PicturePaths out;
  PlanRequest req;
  req.start = request.start;
  req.goal = request.goal;
  req.dp = request.dp;
  req.planner = PlannerKind::kSkeleton;
  PlanResult skeleton = Plan(map, req, stop);
  if (skeleton.outcome == PlanOutcome::kInvalidArgument) {
    return absl::InvalidArgumentError(skeleton.message);
  }
  if (skeleton.ok()) {
    out.paths.push_back({"skeleton (initial)", skeleton.path, PlannerColor(PlannerKind::kSkeleton),
                         /*dashed=*/true});
  } else {
    out.notes.push_back(
        absl::StrCat("skeleton: ", PlanOutcomeName(skeleton.outcome), " (", skeleton.message, ")"));
  }
  const Polyline initial = skeleton.path;
  out.results.push_back(std::move(skeleton));

  bool dp_noted = false;
  for (PlannerKind kind : request.planners) {
    if (kind == PlannerKind::kSkeleton) continue;
    req.planner = kind;
    PlanResult r = Plan(map, req, stop);
    if (r.outcome == PlanOutcome::kInvalidArgument) return absl::InvalidArgumentError(r.message);
    if (r.ok()) {
      out.paths.push_back({std::string(PlannerKindName(kind)), r.path, PlannerColor(kind), false});
    } else {
      out.notes.push_back(absl::StrCat(PlannerKindName(kind), ": ", PlanOutcomeName(r.outcome),
                                       " (", r.message, ")"));
    }
    if ((kind == PlannerKind::kDp || kind == PlannerKind::kDpPlus) && !dp_noted) {
      DPNAV_ASSIGN_OR_RETURN(DpOptions dp, ResolveDpOptions(map, kind, request.dp));
      out.notes.push_back(absl::StrFormat("DP grid: W = %d, cell c = %.6g%s%s", dp.window,
                                          dp.cell_size, request.units.empty() ? "" : " ",
                                          request.units));
      dp_noted = true;
    }
    out.results.push_back(std::move(r));
  }
  if (request.iterations && !initial.empty()) {
    DPNAV_ASSIGN_OR_RETURN(DpOptions dp, ResolveDpOptions(map, PlannerKind::kDp, request.dp));
    DPNAV_ASSIGN_OR_RETURN(out.iterations, DpIterations(initial, map.checker(), dp,
                                                        request.max_iterations_drawn, stop));
  }
  return out;
}

}  // namespace dpnav
