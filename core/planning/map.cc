#include "core/planning/map.h"

#include <array>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"

namespace dpnav {

const std::string& MapName(const Map& map) {
  return std::visit([](const auto& m) -> const std::string& { return m.name; }, map);
}

Box MapBounds(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    return Box{w->origin, w->origin + Vec2(w->width, w->height)};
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
    return absl::InvalidArgumentError(
        absl::StrCat("rectangle world: width and height must be finite and > 0 (got ", w.width,
                     " x ", w.height, ")"));
  }
  if (!FiniteCoord(w.origin.x()) || !FiniteCoord(w.origin.y())) {
    return absl::InvalidArgumentError("rectangle world: origin must be finite");
  }
  if (w.obstacles.size() > kMaxObstacles) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "rectangle world: ", w.obstacles.size(), " obstacles exceed the limit of ", kMaxObstacles));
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
                                                     " cells exceed the limit of ", kMaxGridCells,
                                                     " cells"));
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
    return absl::InvalidArgumentError(
        absl::StrCat("grid: expected ", cells, " cells, got ", g.blocked.size()));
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
    return absl::InvalidArgumentError(
        absl::StrCat("robot radius ", robot_radius, " is larger than the map itself"));
  }
  // The blocked cells as maximal runs along rows, runs with the same extent
  // in consecutive rows merged into one rectangle, each grown by r. The union
  // of the grown boxes is the union of the cells grown by r whatever the
  // decomposition; merging only keeps the count (and the seams) down.
  RectWorld out;
  out.name = g.name;
  out.width = g.width * g.resolution;
  out.height = g.height * g.resolution;
  out.origin = g.origin;
  struct Open {
    int i0, i1, j0;  // Cells [i0, i1) of rows j0 .. the current one.
  };
  std::vector<Open> open, next;
  std::vector<std::array<int, 4>> rects;  // i0, j0, i1, j1 (exclusive).
  for (int j = 0; j <= g.height; ++j) {
    next.clear();
    size_t k = 0;  // Runs of row j, in order, matched against `open` (also in order).
    for (int i = 0; j < g.height && i < g.width;) {
      if (!g.Blocked(i, j)) {
        ++i;
        continue;
      }
      int e = i;
      while (e < g.width && g.Blocked(e, j)) ++e;
      while (k < open.size() && open[k].i0 < i) {
        rects.push_back({open[k].i0, open[k].j0, open[k].i1, j});
        ++k;
      }
      if (k < open.size() && open[k].i0 == i && open[k].i1 == e) {
        next.push_back(open[k++]);
      } else {
        next.push_back({i, e, j});
      }
      i = e;
    }
    for (; k < open.size(); ++k) rects.push_back({open[k].i0, open[k].j0, open[k].i1, j});
    std::swap(open, next);
  }
  if (rects.size() > kMaxObstacles) {
    return absl::ResourceExhaustedError(
        absl::StrCat("grid: inflating by a robot radius gives ", rects.size(),
                     " blocked rectangles, over the limit of ", kMaxObstacles));
  }
  out.obstacles.reserve(rects.size());
  for (const auto& [i0, j0, i1, j1] : rects) {
    // The same formula as OccupancyGrid::CellBox, so box edges are cell lines exactly.
    const Vec2 lo = g.origin + Vec2(i0 * g.resolution, j0 * g.resolution);
    const Vec2 hi = g.origin + Vec2(i1 * g.resolution, j1 * g.resolution);
    out.obstacles.push_back(Box{lo, hi}.Grown(robot_radius));
  }
  return Map(std::move(out));
}

}  // namespace dpnav
