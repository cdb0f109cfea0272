#include "core/planning/path_timing.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace dpnav {

std::vector<double> PathHeadings(const Polyline& path, double goal_heading) {
  const size_t n = path.size();
  std::vector<double> out(n, std::isfinite(goal_heading) ? goal_heading : 0.0);
  // Backwards, so a zero-length segment takes the next one's heading.
  double next = std::isfinite(goal_heading) ? goal_heading : 0.0;
  bool have_next = std::isfinite(goal_heading);
  for (size_t i = n - 1; i-- > 0;) {
    const Vec2 d = path[i + 1] - path[i];
    if (d.x() != 0 || d.y() != 0) {
      const double h = std::atan2(d.y(), d.x());
      if (!have_next) out[n - 1] = h;  // The last real segment's direction.
      next = h;
      have_next = true;
    }
    out[i] = next;
  }
  return out;
}

double SegmentTime(double length, double speed, double acceleration) {
  if (length <= 0) return 0;
  if (acceleration <= 0) return length / speed;
  const double ramp = speed * speed / acceleration;  // Both ramps' distance.
  if (length >= ramp) return 2 * speed / acceleration + (length - ramp) / speed;
  return 2 * std::sqrt(length / acceleration);
}

absl::StatusOr<PathTiming> TimePath(const Polyline& path, double speed, double acceleration) {
  if (!std::isfinite(speed) || speed <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("speed must be finite and > 0 (got ", speed, ")"));
  }
  if (!std::isfinite(acceleration) || acceleration < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("acceleration must be finite and >= 0 (got ", acceleration, ")"));
  }
  PathTiming t;
  t.arrival_s.assign(path.size(), 0);
  for (size_t i = 1; i < path.size(); ++i) {
    t.arrival_s[i] =
        t.arrival_s[i - 1] + SegmentTime((path[i] - path[i - 1]).norm(), speed, acceleration);
  }
  if (!path.empty()) t.eta_s = t.arrival_s.back();
  return t;
}

}  // namespace dpnav
