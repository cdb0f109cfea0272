#include "server/request_validation.h"

#include <algorithm>
#include <climits>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/planning/planner_registry.h"
#include "core/planning/status_macros.h"
#include "server/map_codec.h"
#include "server/plan_orders.h"
#include "server/status_mapping.h"

namespace dpnav::server {
namespace {

int ClampToInt(uint32_t v) { return static_cast<int>(std::min<uint32_t>(v, INT_MAX)); }

}  // namespace

absl::Status CheckMapId(absl::string_view id) {
  if (id.empty()) return absl::InvalidArgumentError("map_id is empty");
  if (!IsWellFormedMapId(id)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "map_id '", id.substr(0, 64), "' is not a dpnav map id (m_ and 32 hex digits)"));
  }
  return absl::OkStatus();
}

absl::Status CheckPoint(const v1::Point& p, absl::string_view what) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, " (", p.x(), ", ", p.y(), ") is not finite"));
  }
  return absl::OkStatus();
}

absl::StatusOr<PlannerKind> ToPlannerKind(v1::Planner planner) {
  if (std::optional<PlannerKind> kind = FromProtoPlanner(planner)) return *kind;
  std::string expected;
  const absl::Span<const PlannerInfo> all = AllPlanners();
  for (size_t k = 0; k < all.size(); ++k) {
    absl::StrAppend(&expected,
                    k == 0                ? ""
                    : k + 1 == all.size() ? " or "
                                          : ", ",
                    v1::Planner_Name(ToProtoPlanner(all[k].kind)));
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown planner ", static_cast<int>(planner), " (expected ", expected, ")"));
}

absl::Status CheckPlanOptions(const v1::PlanOptions& o) {
  DPNAV_RETURN_IF_ERROR(ToPlannerKind(o.planner()).status());
  if (!std::isfinite(o.goal_tolerance()) || o.goal_tolerance() < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "options.goal_tolerance must be finite and >= 0 (got ", o.goal_tolerance(), ")"));
  }
  if (!std::isfinite(o.cell_size()) || o.cell_size() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.cell_size must be finite and >= 0 (got ", o.cell_size(), ")"));
  }
  if (o.has_robot_radius() && (!std::isfinite(o.robot_radius()) || o.robot_radius() < 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.robot_radius must be finite and >= 0 (got ", o.robot_radius(), ")"));
  }
  return absl::OkStatus();
}

std::optional<double> RobotRadiusOf(const v1::PlanOptions& o) {
  if (!o.has_robot_radius()) return std::nullopt;
  return o.robot_radius();
}

PlanRequest ToPlanRequest(const v1::PlanOptions& o, const v1::Point& start, const v1::Point& goal) {
  PlanRequest r;
  r.start = Vec2(start.x(), start.y());
  r.goal = Vec2(goal.x(), goal.y());
  r.planner = ToPlannerKind(o.planner()).value_or(PlannerKind::kDpPlus);
  r.dp.window = ClampToInt(o.window());
  r.dp.cell_size = o.cell_size();
  r.dp.max_iterations = ClampToInt(o.max_iterations());
  r.goal_tolerance = o.goal_tolerance();
  return r;
}

absl::Status CheckPlanPath(const v1::PlanPathRequest& r) {
  DPNAV_RETURN_IF_ERROR(CheckMapId(r.map_id()));
  DPNAV_RETURN_IF_ERROR(CheckPoint(r.start(), "start"));
  DPNAV_RETURN_IF_ERROR(CheckPoint(r.goal(), "goal"));
  DPNAV_RETURN_IF_ERROR(CheckOrderFields(r));
  return CheckPlanOptions(r.options());
}

absl::Status CheckPlanPaths(const v1::PlanPathsRequest& r, int max_batch) {
  DPNAV_RETURN_IF_ERROR(CheckMapId(r.map_id()));
  if (r.queries_size() > max_batch) {
    return absl::ResourceExhaustedError(absl::StrCat("a batch of ", r.queries_size(),
                                                     " queries exceeds the limit of ", max_batch,
                                                     " (--max-batch)"));
  }
  // Each query's own faults are its item's outcome (CheckPlanQuery), not the
  // request's.
  return CheckPlanOptions(r.options());
}

absl::Status CheckPlanQuery(const v1::PlanQuery& q, int k) {
  DPNAV_RETURN_IF_ERROR(CheckPoint(q.start(), absl::StrCat("queries[", k, "].start")));
  return CheckPoint(q.goal(), absl::StrCat("queries[", k, "].goal"));
}

absl::Status CheckValidatePath(const v1::ValidatePathRequest& r, size_t max_points) {
  DPNAV_RETURN_IF_ERROR(CheckMapId(r.map_id()));
  // One point is a robot that stays put (PlanPath's answer when start ==
  // goal): checked as that point.
  if (r.path_size() < 1) return absl::InvalidArgumentError("path is empty (needs 1 point or more)");
  if (static_cast<size_t>(r.path_size()) > max_points) {
    return absl::ResourceExhaustedError(
        absl::StrCat("a path of ", r.path_size(), " points exceeds the limit of ", max_points));
  }
  for (int k = 0; k < r.path_size(); ++k) {
    DPNAV_RETURN_IF_ERROR(CheckPoint(r.path(k), absl::StrCat("path[", k, "]")));
  }
  if (r.has_robot_radius() && (!std::isfinite(r.robot_radius()) || r.robot_radius() < 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot_radius must be finite and >= 0 (got ", r.robot_radius(), ")"));
  }
  return absl::OkStatus();
}

}  // namespace dpnav::server
