#include "client/cli_server/plan_order_flags.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "dpnav/orders.h"

namespace dpnav::cli {

namespace {

// A heading flag in degrees, into radians; nullopt when absent.
absl::StatusOr<std::optional<double>> GetHeading(const ParsedFlags& flags, absl::string_view name) {
  if (!flags.Has(name)) return std::nullopt;
  auto deg = flags.GetDouble(name, 0);
  if (!deg.ok()) return deg.status();
  if (!std::isfinite(*deg))
    return absl::InvalidArgumentError(absl::StrCat("--", name, " must be finite"));
  return *deg * std::numbers::pi / 180;
}

// A finite, non-negative number flag (0 when absent).
absl::StatusOr<double> GetNonNegative(const ParsedFlags& flags, absl::string_view name) {
  auto v = flags.GetDouble(name, 0);
  if (!v.ok()) return v.status();
  if (!std::isfinite(*v) || *v < 0) {
    return absl::InvalidArgumentError(absl::StrCat("--", name, " must be >= 0"));
  }
  return *v;
}

// --min-clearance and --clearance-weight (in [0, 1]), at most one of them.
template <typename Request>
absl::Status AddClearanceFlags(const ParsedFlags& flags, Request* request) {
  auto clearance = GetNonNegative(flags, "min-clearance");
  if (!clearance.ok()) return clearance.status();
  auto weight = GetNonNegative(flags, "clearance-weight");
  if (!weight.ok()) return weight.status();
  if (*weight > 1) return absl::InvalidArgumentError("--clearance-weight must be in [0, 1]");
  if (*clearance > 0 && *weight > 0) {
    return absl::InvalidArgumentError("give --min-clearance or --clearance-weight, not both");
  }
  request->set_min_clearance(*clearance);
  request->set_clearance_weight(*weight);
  return absl::OkStatus();
}

// The flags plan and render share: --via (repeatable), --turning-radius,
// --start-heading, --goal-heading.
template <typename Request>
absl::Status AddSharedOrderFlags(const ParsedFlags& flags, Request* request) {
  for (const std::string& text : flags.GetAll("via")) {
    auto w = ParseWaypoint(text);
    if (!w.ok()) return absl::InvalidArgumentError(absl::StrCat("--via: ", w.status().message()));
    *request->add_waypoints() = *w;
  }
  auto radius = GetNonNegative(flags, "turning-radius");
  if (!radius.ok()) return radius.status();
  request->set_turning_radius(*radius);
  auto start = GetHeading(flags, "start-heading");
  if (!start.ok()) return start.status();
  if (*start) request->set_start_heading(**start);
  auto goal = GetHeading(flags, "goal-heading");
  if (!goal.ok()) return goal.status();
  if (*goal) request->set_goal_heading(**goal);
  return absl::OkStatus();
}

}  // namespace

absl::Status AddOrderFlags(const ParsedFlags& flags, v1::PlanPathRequest* request) {
  if (absl::Status s = AddSharedOrderFlags(flags, request); !s.ok()) return s;
  if (absl::Status s = AddClearanceFlags(flags, request); !s.ok()) return s;
  auto speed = GetNonNegative(flags, "speed");
  if (!speed.ok()) return speed.status();
  request->set_speed(*speed);
  auto accel = GetNonNegative(flags, "acceleration");
  if (!accel.ok()) return accel.status();
  request->set_acceleration(*accel);
  return absl::OkStatus();
}

absl::Status AddRenderOrderFlags(const ParsedFlags& flags, v1::RenderPathRequest* request) {
  if (absl::Status s = AddSharedOrderFlags(flags, request); !s.ok()) return s;
  if (absl::Status s = AddClearanceFlags(flags, request); !s.ok()) return s;
  request->set_show_clearance(flags.Has("show-clearance"));
  return absl::OkStatus();
}

bool IsOrder(const v1::PlanPathRequest& r) {
  return r.waypoints_size() > 0 || r.has_goal_heading() || r.speed() != 0 ||
         r.acceleration() != 0 || r.turning_radius() != 0 || r.has_start_heading() ||
         r.min_clearance() != 0 || r.clearance_weight() != 0;
}

void PrintOrderSummary(const v1::PlanPathResponse& r) {
  std::printf("# waypoints reached %d, min clearance %.6g at (%.6g, %.6g)", r.waypoints_reached(),
              r.min_clearance(), r.min_clearance_at().x(), r.min_clearance_at().y());
  if (r.arrival_s_size() > 0) std::printf(", eta %.6g s", r.eta_s());
  if (r.clearance_target() != 0) std::printf(", clearance target %.6g", r.clearance_target());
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
  if (r.clearance_target() != 0) (*line)["clearance_target"] = r.clearance_target();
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
