#include "core/planning/clearance_plan.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "core/planning/internal/clearance_stitch.h"
#include "core/planning/planner.h"

namespace dpnav {
namespace {

absl::Status CheckWanted(double c) {
  if (!std::isfinite(c) || c <= 0) {
    return absl::InvalidArgumentError("min_clearance must be finite and > 0");
  }
  return absl::OkStatus();
}

}  // namespace

using planning_internal::Stitcher;

absl::StatusOr<Map> ClearanceMap(const Map& map, double c) {
  if (absl::Status s = CheckWanted(c); !s.ok()) return s;
  auto grown = InflateMap(map, c);
  if (!grown.ok()) return grown.status();
  if (!std::holds_alternative<RectWorld>(*grown)) {
    return absl::InternalError("min_clearance: the grown map is not a rectangle world");
  }
  RectWorld& w = std::get<RectWorld>(*grown);
  const Box b = MapBounds(map);
  const double cx = std::min(c, b.Width()), cy = std::min(c, b.Height());
  w.obstacles.push_back({b.min, Vec2(b.min.x() + cx, b.max.y())});
  w.obstacles.push_back({Vec2(b.max.x() - cx, b.min.y()), b.max});
  w.obstacles.push_back({b.min, Vec2(b.max.x(), b.min.y() + cy)});
  w.obstacles.push_back({Vec2(b.min.x(), b.max.y() - cy), b.max});
  return grown;
}

absl::StatusOr<ClearancePlanResult> PlanWithClearance(const PreparedMap& base,
                                                      const PreparedMap& grown,
                                                      const PlanRequest& request, double c,
                                                      const StopCondition& stop) {
  if (absl::Status s = CheckWanted(c); !s.ok()) return s;
  ClearancePlanResult out;
  out.result = Plan(grown, request, stop);
  if (out.result.ok() || planning_internal::FinalOutcome(out.result.outcome)) return out;
  return PlanAlongSkeleton(base, grown, request, c, stop);
}

absl::StatusOr<ClearancePlanResult> PlanAlongSkeleton(const PreparedMap& base,
                                                      const PreparedMap& grown,
                                                      const PlanRequest& request, double c,
                                                      const StopCondition& stop) {
  if (absl::Status s = CheckWanted(c); !s.ok()) return s;
  ClearancePlanResult out;
  PlanRequest skeleton = request;
  skeleton.planner = PlannerKind::kSkeleton;
  out.result = Plan(base, skeleton, stop);
  if (!out.result.ok()) return out;
  Stitcher s{base, grown, request, stop, {}, {}};
  const double step = planning_internal::SampleStep(PathLength(out.result.path), c);
  if (absl::Status st = s.Stitch(out.result.path, step); !st.ok()) return st;
  out.result.path = std::move(s.path);
  out.result.length = PathLength(out.result.path);
  out.fallbacks = std::move(s.fallbacks);
  return out;
}

}  // namespace dpnav
