#include "core/planning/raster.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "core/planning/collision.h"

namespace dpnav {
namespace {

// Relative slack for "the cell ends at the map's edge": W / res is rarely an
// exact integer in floating point, and a last column lost to one ulp would
// block a whole strip of free space. The slack is far below half a cell, so
// cell centres stay strictly inside the map.
constexpr double kEdgeSlack = 1e-9;

absl::StatusOr<Raster> RasterizeGrid(const OccupancyGrid& g) {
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
  if (g.blocked.size() != static_cast<size_t>(cells)) {
    return absl::InvalidArgumentError(
        absl::StrCat("grid: expected ", cells, " cells, got ", g.blocked.size()));
  }
  Raster r;
  r.width = g.width;
  r.height = g.height;
  r.resolution = g.resolution;
  r.origin = g.origin;
  r.diagonal_pinch_blocked = true;
  r.free.resize(g.blocked.size());
  for (size_t k = 0; k < g.blocked.size(); ++k) r.free[k] = g.blocked[k] == 0 ? 1 : 0;
  return r;
}

// The cells [lo, hi] whose closed interval [i*res, (i+1)*res] meets the open
// interval (a, b), clamped to [0, n - 1]; false when there are none.
bool CoveredRange(double a, double b, double res, int n, int* lo, int* hi) {
  if (!(a < b)) return false;  // No interior.
  // Smallest i with (i + 1) * res > a.
  double fl = std::floor(a / res);
  if (fl < -1) fl = -1;
  if (fl > n) return false;
  int i0 = static_cast<int>(fl);
  while (i0 > -1 && static_cast<double>(i0) * res > a) --i0;
  while (static_cast<double>(i0 + 1) * res <= a) ++i0;
  // Largest i with i * res < b.
  double cl = std::ceil(b / res);
  if (cl < 0) return false;
  if (cl > n + 1) cl = n + 1;
  int i1 = static_cast<int>(cl);
  while (i1 < n && static_cast<double>(i1 + 1) * res < b) ++i1;
  while (i1 >= 0 && static_cast<double>(i1) * res >= b) --i1;
  *lo = std::max(i0, 0);
  *hi = std::min(i1, n - 1);
  return *lo <= *hi;
}

absl::StatusOr<Raster> RasterizeRectWorld(const RectWorld& w, double resolution) {
  if (!std::isfinite(resolution) || resolution < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("raster resolution must be finite and >= 0 (got ", resolution, ")"));
  }
  if (!std::isfinite(w.width) || !std::isfinite(w.height) || w.width <= 0 || w.height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("rectangle world: width and height must be finite and > 0 (got ", w.width,
                     " x ", w.height, ")"));
  }
  const double res = resolution == 0 ? DefaultRasterResolution(w) : resolution;
  const double fx = std::ceil(w.width / res - kEdgeSlack);
  const double fy = std::ceil(w.height / res - kEdgeSlack);
  if (!(fx * fy <= static_cast<double>(kMaxRasterCells))) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "raster of ", fx, " x ", fy, " cells (resolution ", res, ") exceeds the limit of ",
        kMaxRasterCells, " cells; use a coarser resolution"));
  }
  Raster r;
  r.width = std::max(1, static_cast<int>(fx));
  r.height = std::max(1, static_cast<int>(fy));
  r.resolution = res;
  r.origin = w.origin;
  r.free.assign(static_cast<size_t>(r.width) * r.height, 1);
  const size_t W = static_cast<size_t>(r.width);
  // Cells reaching past the map's edge are not inside the map.
  const double xlim = w.width + kEdgeSlack * res, ylim = w.height + kEdgeSlack * res;
  for (int i = 0; i < r.width; ++i) {
    if (static_cast<double>(i + 1) * res > xlim) {
      for (int j = 0; j < r.height; ++j) r.free[j * W + i] = 0;
    }
  }
  for (int j = 0; j < r.height; ++j) {
    if (static_cast<double>(j + 1) * res > ylim) {
      std::memset(&r.free[j * W], 0, W);
    }
  }
  // Each box blocks the cell range it covers, row by row (in coordinates
  // from the map's lower left corner).
  const Vec2 o = w.origin;
  for (const Box& b : w.obstacles) {
    int i0, i1, j0, j1;
    if (!CoveredRange(b.min.x() - o.x(), b.max.x() - o.x(), res, r.width, &i0, &i1)) continue;
    if (!CoveredRange(b.min.y() - o.y(), b.max.y() - o.y(), res, r.height, &j0, &j1)) continue;
    for (int j = j0; j <= j1; ++j) std::memset(&r.free[j * W + i0], 0, i1 - i0 + 1);
  }
  // Pinches (boxes touching only at a corner) can fall on a raster vertex
  // whose two other cells are free; the cells around each are blocked so the
  // skeleton never steps diagonally through one. (Seams need nothing: the
  // cells on both sides of one meet a box.)
  const RectCollisionChecker checker(w);
  for (const Vec2& c : checker.blocked_corners()) {
    int i0, i1, j0, j1;
    const double d = 1e-9 * res;
    if (!CoveredRange(c.x() - o.x() - d, c.x() - o.x() + d, res, r.width, &i0, &i1)) continue;
    if (!CoveredRange(c.y() - o.y() - d, c.y() - o.y() + d, res, r.height, &j0, &j1)) continue;
    for (int j = j0; j <= j1; ++j) std::memset(&r.free[j * W + i0], 0, i1 - i0 + 1);
  }
  return r;
}

}  // namespace

void Raster::CellOf(const Vec2& p, int* i, int* j) const {
  const double u = (p.x() - origin.x()) / resolution;
  const double v = (p.y() - origin.y()) / resolution;
  auto clamp_cell = [](double t, int n) {
    if (!(t >= 0)) return 0;  // Also NaN.
    if (t >= n) return n - 1;
    return std::min(static_cast<int>(t), n - 1);
  };
  *i = clamp_cell(u, width);
  *j = clamp_cell(v, height);
}

double DefaultRasterResolution(const RectWorld& world) {
  return std::max(world.width, world.height) / kDefaultRasterCells;
}

absl::StatusOr<Raster> RasterizeMap(const Map& map, double resolution) {
  if (const auto* w = std::get_if<RectWorld>(&map)) return RasterizeRectWorld(*w, resolution);
  return RasterizeGrid(std::get<OccupancyGrid>(map));
}

}  // namespace dpnav
