// Pictures of maps, skeleton graphs and paths as SVG, to see what a planner did: obstacles or
// grid cells, optional raster layers (the thinning image, skeleton pixels),
// the skeleton graph's arcs and vertices, the DP iterations (fading), the
// paths, start and goal, and a legend with the lengths.
//
// The SVG stays small on big maps: grid cells and raster layers are merged
// into maximal rectangles of equal row runs and written as one <path> in cell
// units, so a 1536 x 1504 grid yields one element, not millions.
//
// Element classes (stable; tests and style sheets rely on them):
//   rect.obstacle            one per rectangle-world obstacle (clipped to the map)
//   rect.obstacle-original   the same for `original_map` (before inflation)
//   path.grid-blocked        all blocked cells of a grid (one element)
//   path.grid-blocked-original, path.raster (one per raster layer)
//   path.skeleton-arcs       all arcs (one element), circle.skeleton-vertex each
//   polyline.iteration       one per DP iteration
//   polyline.path            one per path, with data-label
//   polyline.narrow          one per NarrowStretch (data-label: its path's)
//   circle.start, circle.goal, g.legend (text lines), text.title
//   orders (RenderInput::order): ellipse.deviation per waypoint region (a disc
//   or an ellipse), circle.waypoint per waypoint, path.arc per arc of a
//   driven path (data-radius, SVG arc commands), circle.min-clearance at the
//   path's least-clearance point (data-clearance)
//
// Pure functions of their inputs: thread-safe.
#ifndef DPNAV_CORE_RENDER_RENDER_H_
#define DPNAV_CORE_RENDER_RENDER_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"
#include "core/planning/path_arcs.h"
#include "core/planning/prepared_map.h"
#include "core/planning/raster.h"
#include "core/planning/skeleton_graph.h"
#include "core/planning/tour.h"

namespace dpnav {

// World y up (rectangle worlds, ROS maps) or down (MovingAI maps, whose world
// coordinates are the file's cell coordinates with row 0 at the top, so the
// picture looks like the file).
enum class YAxis { kUp, kDown };

struct RenderPath {
  std::string label;  // Legend text, e.g. "dp_plus".
  Polyline points;
  std::string color;  // CSS colour; empty picks one from a palette.
  bool dashed = false;
};

// A stretch of a path drawn under it as a wide translucent band: a passage
// that keeps less than the clearance asked for.
struct NarrowStretch {
  std::string label;  // The path's label.
  Polyline points;
};

// Cells of `raster` whose value is nonzero are filled (its `free` vector is
// read as "set"): the thinning image after N iterations, skeleton pixels.
struct RenderRaster {
  const Raster* raster = nullptr;  // Not owned; must outlive RenderSvg.
  std::string label;               // Legend text; empty = no legend line.
  std::string color = "#9ecae1";
  double opacity = 1.0;
};

// An order's extras: its waypoints and their allowed deviations, the arcs of
// its driven path (path_arcs.h: a tangent segment joins each to the next,
// from the first path's start to its goal), its least-clearance point.
struct RenderOrderLayer {
  std::vector<DeviationRegion> waypoints;
  std::vector<PathArc> arcs;  // Radius 0 (a kept corner) is drawn as a point.
  Vec2 arcs_start{0, 0}, arcs_goal{0, 0};
  std::optional<Vec2> min_clearance_at;
  double min_clearance = 0;
};

struct RenderInput {
  const Map* map = nullptr;                 // Required: the map planned on (inflated).
  const Map* original_map = nullptr;        // Optional: before inflation, drawn darker on top.
  const SkeletonGraph* skeleton = nullptr;  // Optional.
  std::vector<RenderRaster> rasters;        // Drawn in order, above the obstacles.
  std::vector<Polyline> iterations;         // DP iterations, first to last, drawn fading.
  std::vector<RenderPath> paths;            // Initial path first, final path last.
  std::vector<NarrowStretch> narrow;        // Drawn under all paths.
  std::optional<Vec2> start;
  std::optional<Vec2> goal;
  std::string title;               // Empty = the map's name.
  std::vector<std::string> notes;  // Extra legend lines (planner settings...).
  std::optional<RenderOrderLayer> order;
};

// The map (inflated) and skeleton graph of `prepared`; the caller adds paths.
// `prepared` must outlive the input.
RenderInput RenderInputFor(const PreparedMap& prepared);

struct RenderOptions {
  int size_px = 1000;  // The longer side of the map area, in pixels (16..16384).
  YAxis y_axis = YAxis::kUp;
  bool draw_skeleton = true;
  bool draw_skeleton_vertices = true;
  bool draw_legend = true;
  std::string units;  // Appended to lengths in the legend ("mm", "m", "cells").
};

// The SVG document. INVALID_ARGUMENT when the map is missing or invalid,
// size_px is out of range, or a point or raster is malformed.
absl::StatusOr<std::string> RenderSvg(const RenderInput& input, const RenderOptions& options);

// `text` made safe for XML character data and attribute values: & < > " '
// escaped, control characters other than tab and newline dropped, and bytes
// that are not valid UTF-8 replaced by '?'.
std::string XmlEscape(absl::string_view text);

}  // namespace dpnav

#endif  // DPNAV_CORE_RENDER_RENDER_H_
