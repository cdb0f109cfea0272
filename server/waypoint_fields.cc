#include "server/waypoint_fields.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace dpnav::server {

absl::Status CheckWaypoint(const v1::Waypoint& w, const std::string& what) {
  const double values[] = {w.position().x(), w.position().y(), w.allowed_deviation(),
                           w.deviation_x(), w.deviation_y()};
  for (double v : values) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError(absl::StrCat(what, " is not finite"));
  }
  if (w.allowed_deviation() < 0 || w.deviation_x() < 0 || w.deviation_y() < 0) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": deviations must be >= 0"));
  }
  if ((w.deviation_x() > 0) != (w.deviation_y() > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": deviation_x and deviation_y must both be 0 or both > 0"));
  }
  return absl::OkStatus();
}

DeviationRegion ToDeviationRegion(const v1::Waypoint& w) {
  DeviationRegion r;
  r.centre = Vec2(w.position().x(), w.position().y());
  if (w.deviation_x() > 0 || w.deviation_y() > 0) {
    r.rx = w.deviation_x();
    r.ry = w.deviation_y();
  } else {
    r.rx = r.ry = w.allowed_deviation();
  }
  return r;
}

}  // namespace dpnav::server
