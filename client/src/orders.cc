#include "dpnav/orders.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace dpnav {

v1::Waypoint MakeWaypoint(double x, double y, double allowed_deviation) {
  v1::Waypoint w;
  w.mutable_position()->set_x(x);
  w.mutable_position()->set_y(y);
  w.set_allowed_deviation(allowed_deviation);
  return w;
}

v1::Waypoint MakeEllipseWaypoint(double x, double y, double rx, double ry) {
  v1::Waypoint w = MakeWaypoint(x, y, 0);
  w.set_deviation_x(rx);
  w.set_deviation_y(ry);
  return w;
}

absl::StatusOr<v1::Waypoint> ParseWaypoint(absl::string_view text) {
  const std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  auto bad = [&](absl::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat("waypoint '", absl::CHexEscape(text), "': ", why,
                                                   " (want X,Y[,R] or X,Y,RX,RY)"));
  };
  if (parts.size() < 2 || parts.size() > 4) return bad("2 to 4 numbers");
  double v[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < parts.size(); ++k) {
    if (!absl::SimpleAtod(parts[k], &v[k]) || !std::isfinite(v[k])) return bad("not a number");
  }
  if (v[2] < 0 || v[3] < 0) return bad("a deviation must be >= 0");
  if (parts.size() == 4) {
    if ((v[2] > 0) != (v[3] > 0)) return bad("both semi-axes 0 or both > 0");
    return MakeEllipseWaypoint(v[0], v[1], v[2], v[3]);
  }
  return MakeWaypoint(v[0], v[1], v[2]);
}

std::vector<v1::Point> DrivenPath(const v1::PlanPathResponse& r, double step) {
  std::vector<v1::Point> out;
  if (r.arcs_size() == 0 || r.path_size() == 0) return {r.path().begin(), r.path().end()};
  if (!(step > 0)) step = std::numeric_limits<double>::infinity();
  auto add = [&](double x, double y) {
    v1::Point p;
    p.set_x(x);
    p.set_y(y);
    out.push_back(p);
  };
  add(r.path(0).x(), r.path(0).y());
  for (const v1::PathArc& a : r.arcs()) {
    const double len = a.radius() * std::abs(a.sweep());
    const int n =
        a.radius() > 0 ? std::max(1, static_cast<int>(std::min(1e6, std::ceil(len / step)))) : 0;
    for (int i = 0; i <= n; ++i) {
      const double t = a.start_angle() + a.sweep() * i / std::max(n, 1);
      add(a.centre().x() + a.radius() * std::cos(t), a.centre().y() + a.radius() * std::sin(t));
    }
  }
  const v1::Point& g = r.path(r.path_size() - 1);
  add(g.x(), g.y());
  return out;
}

void AddWaypoint(const v1::Waypoint& waypoint, v1::PlanPathRequest* request) {
  *request->add_waypoints() = waypoint;
}

}  // namespace dpnav
