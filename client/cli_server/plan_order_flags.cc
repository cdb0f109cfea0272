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
  auto radius = flags.GetDouble("turning-radius", 0);
  if (!radius.ok()) return radius.status();
  if (!std::isfinite(*radius) || *radius < 0) {
    return absl::InvalidArgumentError("--turning-radius must be >= 0");
  }
  request->set_turning_radius(*radius);
  if (flags.Has("start-heading")) {
    auto deg = flags.GetDouble("start-heading", 0);
    if (!deg.ok()) return deg.status();
    if (!std::isfinite(*deg)) return absl::InvalidArgumentError("--start-heading must be finite");
    request->set_start_heading(*deg * std::numbers::pi / 180);
  }
  auto clearance = flags.GetDouble("min-clearance", 0);
  if (!clearance.ok()) return clearance.status();
  if (!std::isfinite(*clearance) || *clearance < 0) {
    return absl::InvalidArgumentError("--min-clearance must be >= 0");
  }
  request->set_min_clearance(*clearance);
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
  return r.waypoints_size() > 0 || r.has_goal_heading() || r.speed() != 0 ||
         r.acceleration() != 0 || r.turning_radius() != 0 || r.has_start_heading() ||
         r.min_clearance() != 0;
}

void PrintOrderSummary(const v1::PlanPathResponse& r) {
  std::printf("# waypoints reached %d, min clearance %.6g at (%.6g, %.6g)", r.waypoints_reached(),
              r.min_clearance(), r.min_clearance_at().x(), r.min_clearance_at().y());
  if (r.arrival_s_size() > 0) std::printf(", eta %.6g s", r.eta_s());
  std::printf("\n");
  for (const v1::ClearancePassage& f : r.clearance_fallbacks()) {
    std::printf("# clearance fallback: vertices %d..%d keep %.6g\n", f.first_vertex(),
                f.last_vertex(), f.clearance());
  }
  if (r.arcs_size() == 0) return;
  std::printf("# driven length %.6g with %d arcs, %d corners kept sharp", r.driven_length(),
              r.arcs_size() - r.kept_corners_size(), r.kept_corners_size());
  std::printf(", start heading %s, goal heading %s\n",
              r.start_heading_honoured() ? "met" : "not met",
              r.goal_heading_honoured() ? "met" : "not met");
  for (const v1::PathArc& a : r.arcs()) {
    std::printf("arc %.9g %.9g %.9g %.9g %.9g\n", a.centre().x(), a.centre().y(), a.radius(),
                a.start_angle(), a.sweep());
  }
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
  if (r.clearance_fallbacks_size() > 0) {
    nlohmann::ordered_json f = nlohmann::ordered_json::array();
    for (const v1::ClearancePassage& p : r.clearance_fallbacks()) {
      f.push_back({p.first_vertex(), p.last_vertex(), p.clearance()});
    }
    (*line)["clearance_fallbacks"] = std::move(f);
  }
  if (r.arcs_size() == 0) return;
  nlohmann::ordered_json arcs = nlohmann::ordered_json::array();
  for (const v1::PathArc& a : r.arcs()) {
    arcs.push_back({a.centre().x(), a.centre().y(), a.radius(), a.start_angle(), a.sweep()});
  }
  (*line)["arcs"] = std::move(arcs);
  (*line)["driven_length"] = r.driven_length();
  nlohmann::ordered_json kept = nlohmann::ordered_json::array();
  for (int k : r.kept_corners()) kept.push_back(k);
  (*line)["kept_corners"] = std::move(kept);
  (*line)["start_heading_honoured"] = r.start_heading_honoured();
  (*line)["goal_heading_honoured"] = r.goal_heading_honoured();
}

}  // namespace dpnav::cli
