#include "client/cli_server/plan_order_flags.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "absl/strings/str_cat.h"
#include "dpnav/orders.h"

namespace dpnav::cli {

absl::Status AddOrderFlags(const ParsedFlags& flags, v1::PlanPathRequest* request) {
  for (const std::string& text : flags.GetAll("via")) {
    auto w = ParseWaypoint(text);
    if (!w.ok()) return absl::InvalidArgumentError(absl::StrCat("--via: ", w.status().message()));
    AddWaypoint(*w, request);
  }
  if (flags.Has("goal-heading")) {
    auto deg = flags.GetDouble("goal-heading", 0);
    if (!deg.ok()) return deg.status();
    if (!std::isfinite(*deg)) return absl::InvalidArgumentError("--goal-heading must be finite");
    request->set_goal_heading(*deg * std::numbers::pi / 180);
  }
  auto speed = flags.GetDouble("speed", 0);
  if (!speed.ok()) return speed.status();
  if (!std::isfinite(*speed) || *speed < 0) {
    return absl::InvalidArgumentError("--speed must be >= 0");
  }
  request->set_speed(*speed);
  auto accel = flags.GetDouble("acceleration", 0);
  if (!accel.ok()) return accel.status();
  if (!std::isfinite(*accel) || *accel < 0) {
    return absl::InvalidArgumentError("--acceleration must be >= 0");
  }
  request->set_acceleration(*accel);
  return absl::OkStatus();
}

bool IsOrder(const v1::PlanPathRequest& r) {
  return r.waypoints_size() > 0 || r.has_goal_heading() || r.speed() != 0 || r.acceleration() != 0;
}

void PrintOrderSummary(const v1::PlanPathResponse& r) {
  std::printf("# waypoints reached %d, min clearance %.6g at (%.6g, %.6g)", r.waypoints_reached(),
              r.min_clearance(), r.min_clearance_at().x(), r.min_clearance_at().y());
  if (r.arrival_s_size() > 0) std::printf(", eta %.6g s", r.eta_s());
  std::printf("\n");
}

void AddOrderJson(const v1::PlanPathResponse& r, nlohmann::ordered_json* line) {
  (*line)["reached"] = r.waypoints_reached();
  (*line)["min_clearance"] = r.min_clearance();
  if (r.headings_size() > 0) {
    nlohmann::ordered_json h = nlohmann::ordered_json::array();
    for (double v : r.headings()) h.push_back(v);
    (*line)["headings"] = std::move(h);
  }
  if (r.arrival_s_size() > 0) (*line)["eta_s"] = r.eta_s();
}

}  // namespace dpnav::cli
