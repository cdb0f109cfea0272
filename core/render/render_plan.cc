#include "core/render/render_plan.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/planning/clearance_dial.h"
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

absl::Status CheckClearanceFields(const PictureRequest& r) {
  if (!std::isfinite(r.min_clearance) || r.min_clearance < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_clearance must be finite and >= 0 (got ", r.min_clearance, ")"));
  }
  DPNAV_RETURN_IF_ERROR(CheckClearanceWeight(r.clearance_weight));
  if (r.min_clearance != 0 && r.clearance_weight != 0) {
    return absl::InvalidArgumentError("set min_clearance or clearance_weight, not both");
  }
  return absl::OkStatus();
}

// Plans the drawn planners with the request's clearance, or plainly. `grown`
// is the map grown by min_clearance (null without it).
absl::StatusOr<ClearanceWeightResult> PlanPlannerPath(const PreparedMap& map,
                                                      const PreparedMap* grown,
                                                      const PictureRequest& request,
                                                      const PlanRequest& req,
                                                      const StopCondition& stop) {
  if (request.clearance_weight > 0) {
    return PlanWithClearanceWeight(map, req, request.clearance_weight, stop);
  }
  if (grown != nullptr) {
    DPNAV_ASSIGN_OR_RETURN(ClearancePlanResult r,
                           PlanWithClearance(map, *grown, req, request.min_clearance, stop));
    return ClearanceWeightResult{std::move(r), request.min_clearance};
  }
  ClearanceWeightResult plain;
  plain.plan.result = Plan(map, req, stop);
  return plain;
}

// The stretches of `path` the passages cover (vertices first..last).
void AddNarrowStretches(const std::string& label, const Polyline& path,
                        const std::vector<ClearancePassage>& fallbacks,
                        std::vector<NarrowStretch>* out) {
  const int n = static_cast<int>(path.size());
  if (n == 0) return;
  for (const ClearancePassage& f : fallbacks) {
    const int first = std::clamp(f.first_vertex, 0, n - 1);
    const int last = std::clamp(f.last_vertex, first, n - 1);
    Polyline stretch(path.begin() + first, path.begin() + last + 1);
    if (stretch.size() == 1) stretch.push_back(stretch.front());  // A point: still drawn.
    out->push_back({label, std::move(stretch)});
  }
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
  DPNAV_RETURN_IF_ERROR(CheckClearanceFields(request));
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

  const bool clearance = request.min_clearance > 0 || request.clearance_weight > 0;
  if (clearance) out.clearance.emplace_back();
  std::shared_ptr<const PreparedMap> grown;
  if (request.min_clearance > 0 && !request.planners.empty()) {
    DPNAV_ASSIGN_OR_RETURN(Map m, ClearanceMap(map.map(), request.min_clearance));
    DPNAV_ASSIGN_OR_RETURN(grown, PreparedMap::Create(m, {}, stop));
  }
  bool dp_noted = false;
  for (PlannerKind kind : request.planners) {
    if (kind == PlannerKind::kSkeleton) continue;
    req.planner = kind;
    DPNAV_ASSIGN_OR_RETURN(ClearanceWeightResult planned,
                           PlanPlannerPath(map, grown.get(), request, req, stop));
    PlanResult r = std::move(planned.plan.result);
    if (r.outcome == PlanOutcome::kInvalidArgument) return absl::InvalidArgumentError(r.message);
    if (r.ok()) {
      out.paths.push_back({std::string(PlannerKindName(kind)), r.path, PlannerColor(kind), false});
      AddNarrowStretches(out.paths.back().label, r.path, planned.plan.fallbacks, &out.narrow);
      if (clearance) {
        out.notes.push_back(absl::StrFormat("%s: clearance %.6g%s%s: %d passages narrower",
                                            PlannerKindName(kind), planned.clearance_target,
                                            request.units.empty() ? "" : " ", request.units,
                                            static_cast<int>(planned.plan.fallbacks.size())));
      }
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
    if (clearance) {
      out.clearance.push_back({planned.clearance_target, std::move(planned.plan.fallbacks)});
    }
  }
  if (request.iterations && !initial.empty()) {
    DPNAV_ASSIGN_OR_RETURN(DpOptions dp, ResolveDpOptions(map, PlannerKind::kDp, request.dp));
    DPNAV_ASSIGN_OR_RETURN(out.iterations, DpIterations(initial, map.checker(), dp,
                                                        request.max_iterations_drawn, stop));
  }
  return out;
}

}  // namespace dpnav
