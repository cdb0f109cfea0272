#include "core/render/render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <variant>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/planning/status_macros.h"
#include "core/render/internal/render_cells.h"

namespace dpnav {
namespace {

constexpr double kPad = 10;
constexpr double kTitleHeight = 26;
constexpr double kLegendLine = 18;
constexpr double kMinWidth = 420;

// The palette for paths without a colour (colour-blind friendly).
constexpr const char* kPalette[] = {"#e69f00", "#0072b2", "#d55e00", "#009e73",
                                    "#cc79a7", "#56b4e9", "#f0e442", "#000000"};

// The band under a path's narrow stretches.
constexpr char kNarrowColor[] = "#ff00ff";
constexpr char kNarrowOpacity[] = "0.3";

// A number for an SVG attribute: two decimals, trailing zeros dropped.
std::string Num(double v) {
  if (std::abs(v) < 0.005) return "0";
  std::string s = absl::StrFormat("%.2f", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

std::string Len(double v, const std::string& units) {
  std::string s = absl::StrFormat("%.2f", v);
  if (!units.empty()) absl::StrAppend(&s, " ", units);
  return s;
}

// World to pixel coordinates of the map area.
struct Frame {
  Box bounds;
  double scale = 1;  // Pixels per world unit.
  double left = kPad;
  double top = kPad;
  YAxis y_axis = YAxis::kUp;
  double width_px = 0;
  double height_px = 0;

  double X(double x) const { return left + (x - bounds.min.x()) * scale; }
  double Y(double y) const {
    return y_axis == YAxis::kUp ? top + (bounds.max.y() - y) * scale
                                : top + (y - bounds.min.y()) * scale;
  }
  std::string Point(const Vec2& p) const { return absl::StrCat(Num(X(p.x())), ",", Num(Y(p.y()))); }
  // The transform from cell units (i, j) of a lattice with `origin` and
  // `resolution` to pixels.
  std::string CellTransform(const Vec2& origin, double resolution) const {
    const double a = resolution * scale;
    const double d = y_axis == YAxis::kUp ? -a : a;
    return absl::StrCat("matrix(", Num(a), " 0 0 ", Num(d), " ", Num(X(origin.x())), " ",
                        Num(Y(origin.y())), ")");
  }
};

absl::Status CheckPoint(const Vec2& p, absl::string_view what) {
  if (!IsFinite(p)) return absl::InvalidArgumentError(absl::StrCat(what, " is not finite"));
  return absl::OkStatus();
}

// One <path> of merged cell rectangles in cell units under a transform.
void AppendCellPath(const std::vector<render_internal::CellRect>& rects, const Frame& frame,
                    const Vec2& origin, double resolution, absl::string_view cls,
                    absl::string_view fill, double opacity, std::string* out) {
  if (rects.empty()) return;
  absl::StrAppend(out, "<path class=\"", cls, "\" fill=\"", fill, "\"");
  if (opacity < 1) absl::StrAppend(out, " fill-opacity=\"", Num(opacity), "\"");
  absl::StrAppend(out, " shape-rendering=\"crispEdges\" transform=\"",
                  frame.CellTransform(origin, resolution), "\" d=\"");
  for (const render_internal::CellRect& r : rects) {
    absl::StrAppend(out, "M", r.i, " ", r.j, "h", r.w, "v", r.h, "h-", r.w, "z");
  }
  absl::StrAppend(out, "\"/>\n");
}

void AppendRectWorld(const RectWorld& world, const Frame& frame, absl::string_view cls,
                     absl::string_view fill, std::string* out) {
  absl::StrAppend(out, "<g class=\"", cls, "s\" fill=\"", fill, "\">\n");
  for (const Box& b : world.obstacles) {
    // Inflated obstacles may reach past the plane: draw what lies inside.
    const double x0 = std::clamp(b.min.x(), frame.bounds.min.x(), frame.bounds.max.x());
    const double x1 = std::clamp(b.max.x(), frame.bounds.min.x(), frame.bounds.max.x());
    const double y0 = std::clamp(b.min.y(), frame.bounds.min.y(), frame.bounds.max.y());
    const double y1 = std::clamp(b.max.y(), frame.bounds.min.y(), frame.bounds.max.y());
    const double top = std::min(frame.Y(y0), frame.Y(y1));
    absl::StrAppend(out, "<rect class=\"", cls, "\" x=\"", Num(frame.X(x0)), "\" y=\"", Num(top),
                    "\" width=\"", Num((x1 - x0) * frame.scale), "\" height=\"",
                    Num((y1 - y0) * frame.scale), "\"/>\n");
  }
  absl::StrAppend(out, "</g>\n");
}

void AppendMap(const Map& map, const Frame& frame, bool original, bool has_original,
               std::string* out) {
  // With an original map the inflated margin is light and the real obstacles dark.
  const char* fill = (has_original && !original) ? "#b8b8b8" : "#3c3c3c";
  if (const auto* world = std::get_if<RectWorld>(&map)) {
    AppendRectWorld(*world, frame, original ? "obstacle-original" : "obstacle", fill, out);
    return;
  }
  const auto& grid = std::get<OccupancyGrid>(map);
  const auto rects = render_internal::MergeCells(grid.width, grid.height, grid.blocked);
  AppendCellPath(rects, frame, grid.origin, grid.resolution,
                 original ? "grid-blocked-original" : "grid-blocked", fill, 1.0, out);
}

void AppendPolyline(const Polyline& line, const Frame& frame, absl::string_view cls,
                    absl::string_view extra, std::string* out) {
  absl::StrAppend(out, "<polyline class=\"", cls, "\"", extra, " points=\"");
  for (size_t k = 0; k < line.size(); ++k) {
    if (k > 0) out->push_back(' ');
    absl::StrAppend(out, frame.Point(line[k]));
  }
  absl::StrAppend(out, "\"/>\n");
}

void AppendSkeleton(const SkeletonGraph& skeleton, const Frame& frame, bool vertices,
                    std::string* out) {
  if (skeleton.num_arcs() > 0) {
    absl::StrAppend(out,
                    "<path class=\"skeleton-arcs\" fill=\"none\" stroke=\"#4daf4a\" "
                    "stroke-width=\"1.2\" stroke-linejoin=\"round\" d=\"");
    for (const SkeletonGraph::Arc& arc : skeleton.arcs()) {
      for (size_t k = 0; k < arc.polyline.size(); ++k) {
        absl::StrAppend(out, k == 0 ? "M" : (k == 1 ? "L" : " "), frame.Point(arc.polyline[k]));
      }
    }
    absl::StrAppend(out, "\"/>\n");
  }
  if (vertices && skeleton.num_vertices() > 0) {
    absl::StrAppend(out, "<g class=\"skeleton-vertices\" fill=\"#2b7a2b\">\n");
    for (const Vec2& v : skeleton.vertices()) {
      absl::StrAppend(out, "<circle class=\"skeleton-vertex\" cx=\"", Num(frame.X(v.x())),
                      "\" cy=\"", Num(frame.Y(v.y())), "\" r=\"2.2\"/>\n");
    }
    absl::StrAppend(out, "</g>\n");
  }
}

struct LegendLine {
  std::string swatch;  // SVG attributes of a short line; empty = none.
  std::string text;
};

absl::Status ValidateOrder(const RenderOrderLayer& o) {
  for (const DeviationRegion& w : o.waypoints) {
    DPNAV_RETURN_IF_ERROR(CheckPoint(w.centre, "render: a waypoint"));
    if (!(w.rx >= 0 && w.ry >= 0 && std::isfinite(w.rx) && std::isfinite(w.ry))) {
      return absl::InvalidArgumentError("render: a waypoint's deviation must be finite and >= 0");
    }
  }
  for (const PathArc& a : o.arcs) {
    DPNAV_RETURN_IF_ERROR(CheckPoint(a.centre, "render: an arc's centre"));
    if (!(a.radius >= 0 && std::isfinite(a.radius) && std::isfinite(a.start_angle) &&
          std::isfinite(a.sweep))) {
      return absl::InvalidArgumentError("render: malformed arc");
    }
  }
  if (o.min_clearance_at) {
    DPNAV_RETURN_IF_ERROR(CheckPoint(*o.min_clearance_at, "render: the min-clearance point"));
  }
  return absl::OkStatus();
}

absl::Status Validate(const RenderInput& input, const RenderOptions& options) {
  if (input.map == nullptr) return absl::InvalidArgumentError("render: no map given");
  DPNAV_RETURN_IF_ERROR(ValidateMap(*input.map));
  if (input.original_map != nullptr) DPNAV_RETURN_IF_ERROR(ValidateMap(*input.original_map));
  if (options.size_px < 16 || options.size_px > 16384) {
    return absl::InvalidArgumentError(absl::StrCat(
        "render: size must be between 16 and 16384 pixels (got ", options.size_px, ")"));
  }
  for (const RenderRaster& layer : input.rasters) {
    const Raster* r = layer.raster;
    if (r == nullptr) return absl::InvalidArgumentError("render: raster layer without a raster");
    if (r->width < 0 || r->height < 0 ||
        r->free.size() != static_cast<size_t>(r->width) * static_cast<size_t>(r->height) ||
        !(r->resolution > 0) || !std::isfinite(r->resolution) || !IsFinite(r->origin)) {
      return absl::InvalidArgumentError("render: malformed raster layer");
    }
    if (!(layer.opacity >= 0 && layer.opacity <= 1)) {
      return absl::InvalidArgumentError("render: raster opacity must be in [0, 1]");
    }
  }
  for (const Polyline& line : input.iterations) {
    for (const Vec2& p : line) DPNAV_RETURN_IF_ERROR(CheckPoint(p, "render: an iteration point"));
  }
  for (const RenderPath& path : input.paths) {
    for (const Vec2& p : path.points) DPNAV_RETURN_IF_ERROR(CheckPoint(p, "render: a path point"));
  }
  for (const NarrowStretch& n : input.narrow) {
    for (const Vec2& p : n.points) DPNAV_RETURN_IF_ERROR(CheckPoint(p, "render: a narrow point"));
  }
  if (input.start) DPNAV_RETURN_IF_ERROR(CheckPoint(*input.start, "render: start"));
  if (input.goal) DPNAV_RETURN_IF_ERROR(CheckPoint(*input.goal, "render: goal"));
  if (input.order) DPNAV_RETURN_IF_ERROR(ValidateOrder(*input.order));
  return absl::OkStatus();
}

std::string PointText(const Vec2& p) { return absl::StrFormat("(%.6g, %.6g)", p.x(), p.y()); }

// A colour per path: its own, else the palette's.
std::vector<std::string> PathColors(const std::vector<RenderPath>& paths) {
  std::vector<std::string> colors;
  for (size_t k = 0; k < paths.size(); ++k) {
    const RenderPath& path = paths[k];
    colors.push_back(path.color.empty() ? kPalette[k % std::size(kPalette)] : path.color);
  }
  return colors;
}

// The legend: one line per path, the DP iterations, the skeleton graph,
// each labelled raster layer, the start and goal, and the notes.
std::vector<LegendLine> LegendLines(const RenderInput& input, const RenderOptions& options,
                                    const std::vector<std::string>& colors) {
  std::vector<LegendLine> legend;
  for (size_t k = 0; k < input.paths.size(); ++k) {
    const RenderPath& path = input.paths[k];
    std::string swatch = absl::StrCat("stroke=\"", XmlEscape(colors[k]), "\" stroke-width=\"3\"");
    if (path.dashed) absl::StrAppend(&swatch, " stroke-dasharray=\"6 3\"");
    legend.push_back({swatch, absl::StrCat(path.label.empty() ? "path" : path.label, ": length ",
                                           Len(PathLength(path.points), options.units), ", ",
                                           path.points.size(), " points")});
  }
  if (const size_t narrow = input.narrow.size(); narrow > 0) {
    legend.push_back(
        {absl::StrCat("stroke=\"", kNarrowColor, "\" stroke-width=\"10\" stroke-opacity=\"",
                      kNarrowOpacity, "\""),
         absl::StrCat("narrower than the clearance asked: ", narrow, " passages")});
  }
  if (!input.iterations.empty()) {
    legend.push_back({"stroke=\"#6a51a3\" stroke-width=\"1.5\" stroke-opacity=\"0.6\"",
                      absl::StrCat("DP iterations: ", input.iterations.size(), " (length ",
                                   Len(PathLength(input.iterations.front()), options.units), " to ",
                                   Len(PathLength(input.iterations.back()), options.units), ")")});
  }
  if (input.skeleton != nullptr && options.draw_skeleton) {
    legend.push_back({"stroke=\"#4daf4a\" stroke-width=\"1.5\"",
                      absl::StrCat("skeleton graph: ", input.skeleton->num_vertices(),
                                   " vertices, ", input.skeleton->num_arcs(), " arcs")});
  }
  for (const RenderRaster& layer : input.rasters) {
    if (layer.label.empty()) continue;
    legend.push_back(
        {absl::StrCat("stroke=\"", XmlEscape(layer.color), "\" stroke-width=\"8\""), layer.label});
  }
  if (input.start && input.goal) {
    legend.push_back(
        {"", absl::StrCat("start ", PointText(*input.start), "  goal ", PointText(*input.goal))});
  }
  for (const std::string& note : input.notes) legend.push_back({"", note});
  return legend;
}

// The DP iterations, older ones faded out.
void AppendIterations(const std::vector<Polyline>& iterations, const Frame& frame,
                      std::string* out) {
  if (iterations.empty()) return;
  absl::StrAppend(out,
                  "<g class=\"iterations\" fill=\"none\" stroke=\"#6a51a3\" "
                  "stroke-width=\"1.5\" stroke-linejoin=\"round\">\n");
  const size_t n = iterations.size();
  for (size_t k = 0; k < n; ++k) {
    // Older iterations fade out; the latest is the most visible.
    const double opacity = 0.2 + 0.6 * (n == 1 ? 1.0 : static_cast<double>(k) / (n - 1));
    AppendPolyline(
        iterations[k], frame, "iteration",
        absl::StrCat(" data-iteration=\"", k + 1, "\" stroke-opacity=\"", Num(opacity), "\""), out);
  }
  absl::StrAppend(out, "</g>\n");
}

// The narrow stretches, drawn before (under) every path.
void AppendNarrow(const std::vector<NarrowStretch>& narrow, const Frame& frame, std::string* out) {
  for (const NarrowStretch& n : narrow) {
    AppendPolyline(
        n.points, frame, "narrow",
        absl::StrCat(" data-label=\"", XmlEscape(n.label), "\" fill=\"none\" stroke=\"",
                     kNarrowColor, "\" stroke-width=\"14\" stroke-opacity=\"", kNarrowOpacity,
                     "\" stroke-linejoin=\"round\" stroke-linecap=\"round\""),
        out);
  }
}

void AppendPaths(const std::vector<RenderPath>& paths, const std::vector<std::string>& colors,
                 const Frame& frame, std::string* out) {
  for (size_t k = 0; k < paths.size(); ++k) {
    const RenderPath& path = paths[k];
    // Earlier paths are drawn wider, so a later one lying on top of them
    // (a refined path over its initial one) leaves them visible as an outline.
    const size_t n = paths.size();
    const double width = 2.0 + 2.5 * (n == 1 ? 0.0 : static_cast<double>(n - 1 - k) / (n - 1));
    std::string extra = absl::StrCat(
        " data-label=\"", XmlEscape(path.label), "\" fill=\"none\" stroke=\"", XmlEscape(colors[k]),
        "\" stroke-width=\"", Num(width), "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"");
    if (path.dashed) absl::StrAppend(&extra, " stroke-dasharray=\"7 4\"");
    AppendPolyline(path.points, frame, "path", extra, out);
  }
}

void AppendStartAndGoal(const RenderInput& input, const Frame& frame, std::string* out) {
  if (input.start) {
    absl::StrAppend(out, "<circle class=\"start\" cx=\"", Num(frame.X(input.start->x())),
                    "\" cy=\"", Num(frame.Y(input.start->y())),
                    "\" r=\"5\" fill=\"#1a9850\" stroke=\"#000000\"/>\n");
  }
  if (input.goal) {
    absl::StrAppend(out, "<circle class=\"goal\" cx=\"", Num(frame.X(input.goal->x())), "\" cy=\"",
                    Num(frame.Y(input.goal->y())),
                    "\" r=\"5\" fill=\"#d73027\" stroke=\"#000000\"/>\n");
  }
}

// An SVG path of the driven curve: tangent segments and arcs ("A" commands;
// the y axis may flip, which flips the sweep flag), each arc also drawn alone
// as path.arc so it can be found and measured.
void AppendArcs(const RenderOrderLayer& order, const Frame& frame, std::string* out) {
  if (order.arcs.empty()) return;
  std::string d = absl::StrCat("M", frame.Point(order.arcs_start));
  for (const PathArc& a : order.arcs) {
    const Vec2 p0 = a.StartPoint(), p1 = a.EndPoint();
    absl::StrAppend(&d, " L", frame.Point(p0));
    if (a.radius == 0) continue;
    const bool sweep_flag = (a.sweep > 0) == (frame.y_axis == YAxis::kDown);
    const std::string arc_cmd =
        absl::StrCat(" A", Num(a.radius * frame.scale), ",", Num(a.radius * frame.scale), " 0 ",
                     std::abs(a.sweep) > std::numbers::pi ? 1 : 0, ",", sweep_flag ? 1 : 0, " ",
                     frame.Point(p1));
    absl::StrAppend(&d, arc_cmd);
    absl::StrAppend(out, "<path class=\"arc\" data-radius=\"", Num(a.radius), "\" d=\"M",
                    frame.Point(p0), arc_cmd,
                    "\" fill=\"none\" stroke=\"#e7298a\" stroke-width=\"4\" "
                    "stroke-opacity=\"0.5\"/>\n");
  }
  absl::StrAppend(&d, " L", frame.Point(order.arcs_goal));
  absl::StrAppend(out, "<path class=\"driven\" d=\"", d,
                  "\" fill=\"none\" stroke=\"#e7298a\" stroke-width=\"1.5\"/>\n");
}

void AppendOrder(const RenderOrderLayer& order, const Frame& frame, std::string* out) {
  for (const DeviationRegion& w : order.waypoints) {
    const std::string cx = Num(frame.X(w.centre.x())), cy = Num(frame.Y(w.centre.y()));
    if (!w.IsPoint()) {
      absl::StrAppend(out, "<ellipse class=\"deviation\" cx=\"", cx, "\" cy=\"", cy, "\" rx=\"",
                      Num(w.rx * frame.scale), "\" ry=\"", Num(w.ry * frame.scale),
                      "\" fill=\"#ffff99\" fill-opacity=\"0.5\" stroke=\"#b15928\"/>\n");
    }
    absl::StrAppend(out, "<circle class=\"waypoint\" cx=\"", cx, "\" cy=\"", cy,
                    "\" r=\"4\" fill=\"#b15928\" stroke=\"#000000\"/>\n");
  }
  AppendArcs(order, frame, out);
  if (order.min_clearance_at) {
    absl::StrAppend(out, "<circle class=\"min-clearance\" data-clearance=\"",
                    Num(order.min_clearance), "\" cx=\"", Num(frame.X(order.min_clearance_at->x())),
                    "\" cy=\"", Num(frame.Y(order.min_clearance_at->y())),
                    "\" r=\"6\" fill=\"none\" stroke=\"#e31a1c\" stroke-width=\"2\"/>\n");
  }
}

// The legend below the map area.
void AppendLegend(const std::vector<LegendLine>& legend, const Frame& frame, std::string* out) {
  const double y0 = frame.top + frame.height_px + kPad;
  absl::StrAppend(out, "<g class=\"legend\" font-size=\"13\">\n");
  for (size_t k = 0; k < legend.size(); ++k) {
    const double y = y0 + k * kLegendLine + 12;
    double x = kPad;
    if (!legend[k].swatch.empty()) {
      absl::StrAppend(out, "<line x1=\"", Num(x), "\" y1=\"", Num(y - 4), "\" x2=\"", Num(x + 26),
                      "\" y2=\"", Num(y - 4), "\" ", legend[k].swatch, "/>\n");
    }
    x += 34;
    absl::StrAppend(out, "<text x=\"", Num(x), "\" y=\"", Num(y), "\">", XmlEscape(legend[k].text),
                    "</text>\n");
  }
  absl::StrAppend(out, "</g>\n");
}

}  // namespace

RenderInput RenderInputFor(const PreparedMap& prepared) {
  RenderInput input;
  input.map = &prepared.map();
  input.skeleton = &prepared.skeleton();
  return input;
}

absl::StatusOr<std::string> RenderSvg(const RenderInput& input, const RenderOptions& options) {
  DPNAV_RETURN_IF_ERROR(Validate(input, options));
  const Map& map = *input.map;

  Frame frame;
  frame.bounds = MapBounds(map);
  frame.y_axis = options.y_axis;
  const double longer = std::max(frame.bounds.Width(), frame.bounds.Height());
  frame.scale = options.size_px / longer;
  frame.width_px = frame.bounds.Width() * frame.scale;
  frame.height_px = frame.bounds.Height() * frame.scale;
  const std::string title = input.title.empty() ? MapName(map) : input.title;
  if (!title.empty()) frame.top += kTitleHeight;

  // Legend lines first: they decide the picture's height.
  const std::vector<std::string> colors = PathColors(input.paths);
  const std::vector<LegendLine> legend =
      options.draw_legend ? LegendLines(input, options, colors) : std::vector<LegendLine>();

  const double legend_h = legend.empty() ? 0 : legend.size() * kLegendLine + kPad;
  // Wide enough for the longest legend line (13 px sans: at most ~7.5 px a
  // character) and the title, so no text is cut off.
  double text_px = title.size() * 9.0 + 2 * kPad;
  for (const LegendLine& line : legend) {
    text_px = std::max(text_px, 34 + 7.5 * line.text.size() + 2 * kPad);
  }
  const double width =
      std::ceil(std::max({frame.width_px + 2 * kPad, kMinWidth, std::min(text_px, 4000.0)}));
  const double height = std::ceil(frame.top + frame.height_px + kPad + legend_h);

  std::string out;
  out.reserve(1 << 16);
  absl::StrAppend(&out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"", Num(width), "\" height=\"",
                  Num(height), "\" viewBox=\"0 0 ", Num(width), " ", Num(height),
                  "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n");
  absl::StrAppend(&out, "<title>", XmlEscape(title), "</title>\n");
  absl::StrAppend(&out, "<rect class=\"background\" x=\"0\" y=\"0\" width=\"", Num(width),
                  "\" height=\"", Num(height), "\" fill=\"#ffffff\"/>\n");
  if (!title.empty()) {
    absl::StrAppend(&out, "<text class=\"title\" x=\"", Num(kPad), "\" y=\"", Num(kPad + 14),
                    "\" font-size=\"15\" font-weight=\"bold\">", XmlEscape(title), "</text>\n");
  }
  absl::StrAppend(&out, "<rect class=\"map-area\" x=\"", Num(frame.left), "\" y=\"", Num(frame.top),
                  "\" width=\"", Num(frame.width_px), "\" height=\"", Num(frame.height_px),
                  "\" fill=\"#ffffff\" stroke=\"#000000\"/>\n");

  AppendMap(map, frame, /*original=*/false, input.original_map != nullptr, &out);
  if (input.original_map != nullptr) {
    AppendMap(*input.original_map, frame, /*original=*/true, true, &out);
  }
  for (const RenderRaster& layer : input.rasters) {
    const Raster& r = *layer.raster;
    AppendCellPath(render_internal::MergeCells(r.width, r.height, r.free), frame, r.origin,
                   r.resolution, "raster", XmlEscape(layer.color), layer.opacity, &out);
  }
  if (input.skeleton != nullptr && options.draw_skeleton) {
    AppendSkeleton(*input.skeleton, frame, options.draw_skeleton_vertices, &out);
  }
  AppendIterations(input.iterations, frame, &out);
  AppendNarrow(input.narrow, frame, &out);
  AppendPaths(input.paths, colors, frame, &out);
  if (input.order) AppendOrder(*input.order, frame, &out);
  AppendStartAndGoal(input, frame, &out);
  if (!legend.empty()) AppendLegend(legend, frame, &out);
  absl::StrAppend(&out, "</svg>\n");
  return out;
}

std::string XmlEscape(absl::string_view text) {
  std::string out;
  out.reserve(text.size());
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  size_t k = 0;
  while (k < n) {
    const unsigned char c = s[k];
    if (c < 0x80) {
      switch (c) {
        case '&':
          out += "&amp;";
          break;
        case '<':
          out += "&lt;";
          break;
        case '>':
          out += "&gt;";
          break;
        case '"':
          out += "&quot;";
          break;
        case '\'':
          out += "&apos;";
          break;
        case '\t':
        case '\n':
          out.push_back(static_cast<char>(c));
          break;
        default:
          if (c >= 0x20 && c != 0x7f) out.push_back(static_cast<char>(c));
          break;  // Other control characters are not allowed in XML 1.0.
      }
      ++k;
      continue;
    }
    // A multi-byte UTF-8 sequence: copy it when valid, else one '?' per byte.
    int len = 0;
    uint32_t cp = 0;
    if (c >= 0xc2 && c <= 0xdf) {
      len = 2, cp = c & 0x1f;
    } else if (c >= 0xe0 && c <= 0xef) {
      len = 3, cp = c & 0x0f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4, cp = c & 0x07;
    }
    bool valid = len > 0 && k + len <= n;
    for (int m = 1; valid && m < len; ++m) {
      if ((s[k + m] & 0xc0) != 0x80) valid = false;
      cp = (cp << 6) | (s[k + m] & 0x3f);
    }
    if (valid) {
      const uint32_t min_cp = len == 2 ? 0x80 : (len == 3 ? 0x800 : 0x10000);
      valid = cp >= min_cp && cp <= 0x10ffff && !(cp >= 0xd800 && cp <= 0xdfff) && cp != 0xfffe &&
              cp != 0xffff;
    }
    if (valid) {
      out.append(text.data() + k, len);
      k += len;
    } else {
      out.push_back('?');
      ++k;
    }
  }
  return out;
}

}  // namespace dpnav
