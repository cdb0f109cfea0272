#include "core/planning/planner_registry.h"

#include <iterator>
#include <string>
#include <variant>

#include "absl/strings/str_cat.h"
#include "core/planning/dp_refiner.h"

namespace dpnav {
namespace {

bool Stopped(const absl::Status& status) {
  return status.code() == absl::StatusCode::kDeadlineExceeded ||
         status.code() == absl::StatusCode::kCancelled;
}

// The outcome for a visibility graph that `PreparedMap::visibility` could
// not give: the caller's stop, or the planner cannot run on this map.
PlanOutcome Unavailable(const absl::Status& status, PlanResult* result) {
  result->message = std::string(status.message());
  switch (status.code()) {
    case absl::StatusCode::kCancelled:
      return PlanOutcome::kCancelled;
    case absl::StatusCode::kDeadlineExceeded:
      return PlanOutcome::kDeadlineExceeded;
    default:
      result->message =
          absl::StrCat("the visibility planner cannot run on this map: ", status.message());
      return PlanOutcome::kPlannerUnavailable;
  }
}

PlanOutcome SearchVisibility(const PreparedMap& map, const Vec2& start, const Vec2& goal,
                             const StopCondition& stop, Polyline* initial, PlanResult* result) {
  auto vis = map.visibility(stop);
  if (!vis.ok()) return Unavailable(vis.status(), result);
  const PlanOutcome outcome =
      (*vis)->ShortestPath(start, goal, map.checker(), stop, initial, &result->counters);
  result->exact = outcome == PlanOutcome::kOk;
  result->counters.graph_vertices = (*vis)->num_nodes();
  result->counters.graph_arcs = (*vis)->num_edges();
  return outcome;
}

PlanOutcome SearchSkeleton(const PreparedMap& map, const Vec2& start, const Vec2& goal,
                           const StopCondition& stop, Polyline* initial, PlanResult* result) {
  const CollisionChecker& checker = map.checker();
  PlanOutcome outcome =
      map.skeleton().ShortestPath(start, goal, checker, stop, initial, &result->counters);
  result->counters.graph_vertices = map.skeleton().num_vertices();
  result->counters.graph_arcs = map.skeleton().num_arcs();
  // The conservative raster closes passages narrower than a raster cell (of
  // positive width: seams between touching pieces are blocked in the exact
  // map too), so on rectangle worlds, inflated grids included, the skeleton
  // can miss paths the exact map has; the exact visibility graph settles
  // those queries. Uninflated grids are rasterised cell for cell, so their
  // skeleton keeps every passage and needs no fallback.
  if (outcome == PlanOutcome::kNoPath && std::holds_alternative<RectWorld>(map.map())) {
    auto vis = map.visibility(stop);
    if (!vis.ok() && Stopped(vis.status())) return Unavailable(vis.status(), result);
    // A graph over its limits: the chosen planner did run, so its NO_PATH
    // stands, after the empty graph's direct line-of-sight check.
    const VisibilityGraph empty;
    const VisibilityGraph& fallback = vis.ok() ? **vis : empty;
    outcome = fallback.ShortestPath(start, goal, checker, stop, initial, &result->counters);
    result->visibility_fallback = outcome == PlanOutcome::kOk;
  }
  return outcome;
}

PlanOutcome RunRefineDp(const PreparedMap& map, const Polyline& initial, const DpOptions& dp,
                        const StopCondition& stop, PlanResult* result) {
  return RefineDp(initial, map.checker(), dp, stop, &result->path, &result->counters);
}

PlanOutcome RunRefineDpPlus(const PreparedMap& map, const Polyline& initial, const DpOptions& dp,
                            const StopCondition& stop, PlanResult* result) {
  auto vis = map.refinement_visibility(stop);
  if (!vis.ok()) return Unavailable(vis.status(), result);
  return RefineDpPlus(initial, map.checker(), dp, stop, &result->path, &result->counters, *vis,
                      &result->exact);
}

// In PlannerKind order (GetPlannerInfo indexes it). The paper's W = 3; the
// iteration limits: the paper's DP converges in tens of iterations, dp_plus
// in a few (each is a taut pull and a corner search).
constexpr PlannerInfo kPlanners[] = {
    {PlannerKind::kDpPlus, "dp_plus", true, 3, 200, SearchSkeleton, RunRefineDpPlus},
    {PlannerKind::kDp, "dp", true, 3, 1000, SearchSkeleton, RunRefineDp},
    {PlannerKind::kSkeleton, "skeleton", false, 0, 0, SearchSkeleton, nullptr},
    {PlannerKind::kVisibility, "visibility", false, 0, 0, SearchVisibility, nullptr},
};

constexpr bool InKindOrder() {
  for (size_t k = 0; k < std::size(kPlanners); ++k) {
    if (static_cast<size_t>(kPlanners[k].kind) != k) return false;
  }
  return true;
}
static_assert(InKindOrder(), "kPlanners must list the planners in PlannerKind order");

}  // namespace

absl::Span<const PlannerInfo> AllPlanners() { return kPlanners; }

const PlannerInfo& GetPlannerInfo(PlannerKind kind) { return kPlanners[static_cast<size_t>(kind)]; }

const PlannerInfo* FindPlannerByName(absl::string_view name) {
  for (const PlannerInfo& p : kPlanners) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

}  // namespace dpnav
