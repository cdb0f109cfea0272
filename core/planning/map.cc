#include "core/planning/map.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "core/planning/internal/distance_transform.h"

namespace dpnav {

const std::string& MapName(const Map& map) {
  return std::visit([](const auto& m) -> const std::string& { return m.name; }, map);
}

Box MapBounds(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    return Box{Vec2(0, 0), Vec2(w->width, w->height)};
  }
  const auto& g = std::get<OccupancyGrid>(map);
  return Box{g.origin, g.origin + Vec2(g.width * g.resolution, g.height * g.resolution)};
}

namespace {

// Coordinates beyond this magnitude are refused: doubles lose the precision
// the collision test needs (and no real map is that large).
constexpr double kMaxCoordinate = 1e12;

bool FiniteCoord(double v) { return std::isfinite(v) && std::abs(v) <= kMaxCoordinate; }

absl::Status ValidateRectWorld(const RectWorld& w) {
  if (!FiniteCoord(w.width) || !FiniteCoord(w.height) || w.width <= 0 || w.height <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "rectangle world: width and height must be finite and > 0 (got ", w.width, " x ",
        w.height, ")"));
  }
  if (w.obstacles.size() > kMaxObstacles) {
    return absl::ResourceExhaustedError(absl::StrCat("rectangle world: ", w.obstacles.size(),
                                                     " obstacles exceed the limit of ",
                                                     kMaxObstacles));
  }
  for (size_t k = 0; k < w.obstacles.size(); ++k) {
    const Box& b = w.obstacles[k];
    if (!FiniteCoord(b.min.x()) || !FiniteCoord(b.min.y()) || !FiniteCoord(b.max.x()) ||
        !FiniteCoord(b.max.y())) {
      return absl::InvalidArgumentError(
          absl::StrCat("rectangle world: obstacle ", k, " has a non-finite coordinate"));
    }
    if (b.min.x() > b.max.x() || b.min.y() > b.max.y()) {
      return absl::InvalidArgumentError(
          absl::StrCat("rectangle world: obstacle ", k, " has min > max"));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateGrid(const OccupancyGrid& g) {
  if (g.width <= 0 || g.height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid: width and height must be > 0 (got ", g.width, " x ", g.height, ")"));
  }
  const int64_t cells = int64_t{g.width} * g.height;
  if (cells > kMaxGridCells) {
    return absl::ResourceExhaustedError(absl::StrCat("grid: ", g.width, " x ", g.height,
                                                     " cells exceed the limit of ",
                                                     kMaxGridCells, " cells"));
  }
  if (!FiniteCoord(g.resolution) || g.resolution <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid: resolution must be finite and > 0 (got ", g.resolution, ")"));
  }
  if (!FiniteCoord(g.origin.x()) || !FiniteCoord(g.origin.y())) {
    return absl::InvalidArgumentError("grid: origin must be finite");
  }
  if (!FiniteCoord(g.width * g.resolution) || !FiniteCoord(g.height * g.resolution)) {
    return absl::InvalidArgumentError("grid: extent too large");
  }
  if (g.blocked.size() != static_cast<size_t>(cells)) {
    return absl::InvalidArgumentError(absl::StrCat("grid: expected ", cells, " cells, got ",
                                                   g.blocked.size()));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidateMap(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) return ValidateRectWorld(*w);
  return ValidateGrid(std::get<OccupancyGrid>(map));
}

absl::StatusOr<Map> InflateMap(const Map& map, double robot_radius) {
  if (!std::isfinite(robot_radius) || robot_radius < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot radius must be finite and >= 0 (got ", robot_radius, ")"));
  }
  if (robot_radius == 0) return map;
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    RectWorld out = *w;
    for (Box& b : out.obstacles) b = b.Grown(robot_radius);
    return Map(std::move(out));
  }
  const auto& g = std::get<OccupancyGrid>(map);
  const double r_cells = robot_radius / g.resolution;
  if (r_cells > std::max(g.width, g.height) * 2.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "robot radius ", robot_radius, " is larger than the map itself"));
  }
  // A cell is blocked when some blocked cell's square is closer than r to its
  // square. min over e in {-1,0,1} of |d - e| = max(0, |d| - 1) per axis, so
  // this is a dilation by the open disc of radius r (cell centres, exact EDT)
  // followed by a dilation by the 3 x 3 square.
  std::vector<double> d2 = planning_internal::SquaredDistanceToBlocked(g.blocked, g.width, g.height);
  const double r2 = r_cells * r_cells;
  std::vector<uint8_t> disc(g.blocked.size());
  for (size_t k = 0; k < d2.size(); ++k) disc[k] = d2[k] < r2 ? 1 : 0;
  OccupancyGrid out = g;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      bool b = false;
      for (int dj = -1; dj <= 1 && !b; ++dj) {
        const int jj = j + dj;
        if (jj < 0 || jj >= g.height) continue;
        for (int di = -1; di <= 1 && !b; ++di) {
          const int ii = i + di;
          if (ii < 0 || ii >= g.width) continue;
          b = disc[static_cast<size_t>(jj) * g.width + ii] != 0;
        }
      }
      out.blocked[static_cast<size_t>(j) * g.width + i] = b ? 1 : 0;
    }
  }
  return Map(std::move(out));
}

}  // namespace dpnav
