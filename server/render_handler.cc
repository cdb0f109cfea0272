#include "server/render_handler.h"

#include <climits>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/planning/path_clearance.h"
#include "core/planning/status_macros.h"
#include "core/render/render.h"
#include "core/render/render_plan.h"
#include "core/render/render_png.h"
#include "server/render_orders.h"
#include "server/request_validation.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"

namespace dpnav::server {
namespace {

int ClampToInt(uint32_t v) { return static_cast<int>(std::min<uint32_t>(v, INT_MAX)); }

// The planners drawn after the skeleton path, in request order, without the
// skeleton itself (always drawn first). The request passed CheckRenderPath.
std::vector<PlannerKind> DrawnPlanners(const v1::RenderPathRequest& r) {
  if (r.planners_size() == 0) return {PlannerKind::kDp, PlannerKind::kDpPlus};
  std::vector<PlannerKind> out;
  for (int k = 0; k < r.planners_size(); ++k) {
    const PlannerKind kind =
        ToPlannerKind(static_cast<v1::Planner>(r.planners(k))).value_or(PlannerKind::kDpPlus);
    if (kind != PlannerKind::kSkeleton) out.push_back(kind);
  }
  return out;
}

}  // namespace

absl::Status CheckRenderPath(const v1::RenderPathRequest& r) {
  DPNAV_RETURN_IF_ERROR(CheckMapId(r.map_id()));
  DPNAV_RETURN_IF_ERROR(CheckPoint(r.start(), "start"));
  DPNAV_RETURN_IF_ERROR(CheckPoint(r.goal(), "goal"));
  if (r.planners_size() > kRenderMaxPlanners) {
    return absl::InvalidArgumentError(
        absl::StrCat("planners: ", r.planners_size(), " given, at most ", kRenderMaxPlanners));
  }
  std::vector<PlannerKind> seen;
  for (int k = 0; k < r.planners_size(); ++k) {
    DPNAV_ASSIGN_OR_RETURN(PlannerKind kind,
                           ToPlannerKind(static_cast<v1::Planner>(r.planners(k))));
    for (PlannerKind s : seen) {
      if (s == kind) {
        return absl::InvalidArgumentError(
            absl::StrCat("planners[", k, "]: ", PlannerKindName(kind), " given twice"));
      }
    }
    seen.push_back(kind);
  }
  if (r.size_px() != 0 && (r.size_px() < kRenderMinSizePx || r.size_px() > kRenderMaxSizePx)) {
    return absl::InvalidArgumentError(
        absl::StrCat("size_px must be 0 (default ", kRenderDefaultSizePx, ") or in ",
                     kRenderMinSizePx, "..", kRenderMaxSizePx, " (got ", r.size_px(), ")"));
  }
  if (r.iterations_drawn() > kRenderMaxIterationsDrawn) {
    return absl::InvalidArgumentError(absl::StrCat("iterations_drawn must be at most ",
                                                   kRenderMaxIterationsDrawn, " (got ",
                                                   r.iterations_drawn(), ")"));
  }
  if (!v1::ImageFormat_IsValid(r.format())) {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown image format ", static_cast<int>(r.format()),
                     " (expected IMAGE_FORMAT_SVG or IMAGE_FORMAT_PNG)"));
  }
  if (!std::isfinite(r.cell_size()) || r.cell_size() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("cell_size must be finite and >= 0 (got ", r.cell_size(), ")"));
  }
  if (r.has_robot_radius() && (!std::isfinite(r.robot_radius()) || r.robot_radius() < 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot_radius must be finite and >= 0 (got ", r.robot_radius(), ")"));
  }
  if (r.title().size() > kRenderMaxTitleBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("title: ", r.title().size(), " bytes, at most ", kRenderMaxTitleBytes));
  }
  if (r.units().size() > kRenderMaxUnitsBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("units: ", r.units().size(), " bytes, at most ", kRenderMaxUnitsBytes));
  }
  return CheckRenderOrder(r);
}

namespace {

// The paths the request asks to draw, and how.
PictureRequest PictureRequestFor(const v1::RenderPathRequest& request) {
  PictureRequest picture;
  picture.start = Vec2(request.start().x(), request.start().y());
  picture.goal = Vec2(request.goal().x(), request.goal().y());
  picture.planners = DrawnPlanners(request);
  picture.dp.window = ClampToInt(request.window());
  picture.dp.cell_size = request.cell_size();
  picture.dp.max_iterations = ClampToInt(request.max_iterations());
  picture.iterations = request.show_iterations();
  picture.max_iterations_drawn = request.iterations_drawn() == 0
                                     ? static_cast<int>(kRenderDefaultIterationsDrawn)
                                     : static_cast<int>(request.iterations_drawn());
  picture.units = request.units();
  picture.min_clearance = request.min_clearance();
  picture.clearance_weight = request.clearance_weight();
  return picture;
}

RenderOptions RenderOptionsFor(const v1::RenderPathRequest& request) {
  RenderOptions options;
  options.size_px = request.size_px() == 0 ? static_cast<int>(kRenderDefaultSizePx)
                                           : ClampToInt(request.size_px());
  options.y_axis = request.y_down() ? YAxis::kDown : YAxis::kUp;
  options.draw_skeleton = !request.has_show_skeleton() || request.show_skeleton();
  options.draw_skeleton_vertices = !request.has_show_vertices() || request.show_vertices();
  options.units = request.units();
  return options;
}

// The clearance figures of the k-th path (planned with a clearance).
void SetClearance(const PreparedMap& prepared, const PicturePaths& planned, size_t k,
                  v1::RenderedPath* out) {
  if (k == 0 || k >= planned.clearance.size()) return;
  const PictureClearance& c = planned.clearance[k];
  out->set_clearance_target(c.target);
  out->set_clearance_fallbacks(static_cast<uint32_t>(c.fallbacks.size()));
  const PlanResult& r = planned.results[k];
  if (r.ok()) out->set_min_clearance(MinClearance(prepared.map(), r.path).clearance);
}

}  // namespace

grpc::Status RenderPathOnMap(const PreparedMap& prepared, const v1::RenderPathRequest& request,
                             const StopCondition& stop, Metrics* metrics,
                             v1::RenderPathResponse* response) {
  const absl::Time started = absl::Now();
  const PictureRequest picture = PictureRequestFor(request);
  absl::StatusOr<PicturePaths> planned = PlanPicturePaths(prepared, picture, stop);
  if (!planned.ok()) return ToGrpcStatus(planned.status());

  // One entry per planner: the skeleton first, then the drawn planners.
  std::vector<PlannerKind> kinds = {PlannerKind::kSkeleton};
  kinds.insert(kinds.end(), picture.planners.begin(), picture.planners.end());
  if (planned->results.size() != kinds.size()) {
    return grpc::Status(grpc::StatusCode::INTERNAL, "render: planner results out of step");
  }
  for (size_t k = 0; k < kinds.size(); ++k) {
    const PlanResult& r = planned->results[k];
    if (metrics != nullptr) {
      metrics->RecordPlan(PlannerKindName(kinds[k]), PlanOutcomeName(r.outcome), r.total_us * 1e-6);
    }
    // Deadline, cancel and invalid arguments are faults of the call (the
    // status table); the other outcomes are reported per path.
    if (OutcomeIsRpcError(r.outcome)) {
      return OutcomeRpcStatus(r.outcome, absl::StrCat(PlannerKindName(kinds[k]), ": ", r.message));
    }
    v1::RenderedPath* out = response->add_paths();
    out->set_planner(ToProtoPlanner(kinds[k]));
    out->set_label(k == 0 ? "skeleton (initial)" : std::string(PlannerKindName(kinds[k])));
    out->set_outcome(ToProtoOutcome(r.outcome));
    out->set_message(EscapeUntrusted(r.message));
    out->set_length(r.ok() ? r.length : 0);
    out->set_points(static_cast<uint32_t>(r.ok() ? r.path.size() : 0));
    out->set_plan_us(static_cast<int64_t>(r.total_us));
    SetClearance(prepared, *planned, k, out);
  }
  for (const Polyline& it : planned->iterations) response->add_iteration_lengths(PathLength(it));
  if (StopReason why = stop.Check(); why != StopReason::kNone) {
    return OutcomeRpcStatus(
        why == StopReason::kCancelled ? PlanOutcome::kCancelled : PlanOutcome::kDeadlineExceeded,
        why == StopReason::kCancelled ? "cancelled before drawing"
                                      : "deadline exceeded before drawing");
  }

  RenderInput input = RenderInputFor(prepared);
  input.paths = std::move(planned->paths);
  input.narrow = std::move(planned->narrow);
  input.iterations = std::move(planned->iterations);
  input.notes = std::move(planned->notes);
  input.start = picture.start;
  input.goal = picture.goal;
  input.title = request.title();
  if (absl::Status s = AddRenderOrder(prepared, request, stop, &input); !s.ok()) {
    return ToGrpcStatus(s);
  }
  absl::StatusOr<std::string> svg = RenderSvg(input, RenderOptionsFor(request));
  if (!svg.ok()) return ToGrpcStatus(svg.status());

  if (request.format() == v1::IMAGE_FORMAT_PNG) {
    absl::StatusOr<std::string> png = SvgToPng(*svg, stop);
    if (!png.ok()) return ToGrpcStatus(png.status());
    response->set_image(*std::move(png));
    response->set_content_type("image/png");
    response->set_format(v1::IMAGE_FORMAT_PNG);
  } else {
    response->set_image(*std::move(svg));
    response->set_content_type("image/svg+xml");
    response->set_format(v1::IMAGE_FORMAT_SVG);
  }
  response->set_render_us(absl::ToInt64Microseconds(absl::Now() - started));
  return grpc::Status::OK;
}

grpc::Status RenderPathJob(MapRegistry& registry, Metrics* metrics,
                           const v1::RenderPathRequest& request, const StopCondition& stop,
                           absl::Time arrival, v1::RenderPathResponse* response) {
  const absl::Time started = absl::Now();
  if (metrics != nullptr) metrics->RecordQueueWait(absl::ToDoubleSeconds(started - arrival));
  std::optional<double> radius;
  if (request.has_robot_radius()) radius = request.robot_radius();
  auto prepared = registry.Acquire(request.map_id(), radius, stop);
  if (!prepared.ok()) return ToGrpcStatus(prepared.status());
  grpc::Status status = RenderPathOnMap(**prepared, request, stop, metrics, response);
  response->set_queue_us(absl::ToInt64Microseconds(started - arrival));
  return status;
}

}  // namespace dpnav::server
