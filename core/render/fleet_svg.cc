#include "core/render/fleet_svg.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/render/internal/render_cells.h"

namespace dpnav {
namespace {

constexpr double kPad = 10;
constexpr double kTitleH = 24;

std::string Num(double v) {
  if (std::abs(v) < 0.0005) return "0";
  std::string s = absl::StrFormat("%.3f", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

// World to pixels: the map's bounds scaled into the map area.
struct Frame {
  Box bounds;
  double scale = 1;
  YAxis y_axis = YAxis::kUp;
  double X(double x) const { return kPad + (x - bounds.min.x()) * scale; }
  double Y(double y) const {
    return kTitleH + (y_axis == YAxis::kUp ? bounds.max.y() - y : y - bounds.min.y()) * scale;
  }
};

const char* const kColors[] = {"#e41a1c", "#377eb8", "#4daf4a", "#984ea3", "#ff7f00",
                               "#a65628", "#f781bf", "#999999", "#66c2a5", "#1b9e77"};

absl::Status CheckRobot(const FleetSvgRobot& r, size_t k) {
  const bool ok = !r.points.empty() && r.points.size() == r.times.size() &&
                  std::isfinite(r.radius) && r.radius >= 0;
  if (!ok) {
    return absl::InvalidArgumentError(absl::StrCat("fleet picture: robot ", k,
                                                   ": no points, points and times differ in number "
                                                   "or a bad radius"));
  }
  for (size_t i = 0; i < r.points.size(); ++i) {
    if (!IsFinite(r.points[i]) || !std::isfinite(r.times[i]) || r.times[i] < 0 ||
        (i > 0 && r.times[i] < r.times[i - 1])) {
      return absl::InvalidArgumentError(
          absl::StrCat("fleet picture: robot ", k, ": point ", i, " not finite or out of order"));
    }
  }
  return absl::OkStatus();
}

void AppendMap(const Map& map, const Frame& f, std::string* out) {
  if (const auto* g = std::get_if<OccupancyGrid>(&map)) {
    const double a = g->resolution * f.scale;
    absl::StrAppend(out,
                    "<path class=\"grid-blocked\" fill=\"#404040\" shape-rendering=\"crispEdges\" "
                    "transform=\"matrix(",
                    Num(a), " 0 0 ", Num(f.y_axis == YAxis::kUp ? -a : a), " ",
                    Num(f.X(g->origin.x())), " ", Num(f.Y(g->origin.y())), ")\" d=\"");
    for (const auto& r : render_internal::MergeCells(g->width, g->height, g->blocked)) {
      absl::StrAppend(out, "M", r.i, " ", r.j, "h", r.w, "v", r.h, "h-", r.w, "z");
    }
    absl::StrAppend(out, "\"/>\n");
    return;
  }
  const RectWorld& w = std::get<RectWorld>(map);
  for (const Box& b : w.obstacles) {
    const double x0 = std::max(b.min.x(), f.bounds.min.x()),
                 x1 = std::min(b.max.x(), f.bounds.max.x());
    const double y0 = std::max(b.min.y(), f.bounds.min.y()),
                 y1 = std::min(b.max.y(), f.bounds.max.y());
    if (x1 <= x0 || y1 <= y0) continue;
    const double top = std::min(f.Y(y0), f.Y(y1));
    absl::StrAppend(out, "<rect class=\"obstacle\" fill=\"#404040\" x=\"", Num(f.X(x0)), "\" y=\"",
                    Num(top), "\" width=\"", Num((x1 - x0) * f.scale), "\" height=\"",
                    Num((y1 - y0) * f.scale), "\"/>\n");
  }
}

// Route, start, goal and the moving disc of one robot.
void AppendRobot(const FleetSvgRobot& r, const char* color, const Frame& f, double duration,
                 const FleetSvgOptions& o, std::string* out) {
  absl::StrAppend(out, "<polyline class=\"fleet-route\" fill=\"none\" stroke=\"", color,
                  "\" stroke-opacity=\"0.5\" stroke-width=\"1.5\" points=\"");
  for (const Vec2& p : r.points) absl::StrAppend(out, Num(f.X(p.x())), ",", Num(f.Y(p.y())), " ");
  absl::StrAppend(out, "\"/>\n");
  const double mark = std::max(3.0, r.radius * f.scale * 0.6);
  const Vec2& s = r.points.front();
  absl::StrAppend(out, "<rect class=\"fleet-start\" fill=\"none\" stroke=\"", color, "\" x=\"",
                  Num(f.X(s.x()) - mark), "\" y=\"", Num(f.Y(s.y()) - mark), "\" width=\"",
                  Num(2 * mark), "\" height=\"", Num(2 * mark), "\"/>\n");
  const Vec2& g = r.points.back();
  absl::StrAppend(out, "<circle class=\"fleet-goal\" fill=\"none\" stroke=\"", color, "\" cx=\"",
                  Num(f.X(g.x())), "\" cy=\"", Num(f.Y(g.y())), "\" r=\"", Num(mark), "\"/>\n");
  const std::string label = XmlEscape(r.label);
  absl::StrAppend(out, "<circle class=\"fleet-robot\" data-label=\"", label, "\" fill=\"", color,
                  "\" fill-opacity=\"0.8\" cx=\"0\" cy=\"0\" r=\"",
                  Num(std::max(1.0, r.radius * f.scale)), "\"><title>", label, "</title>");
  // keyTimes must start at 0 and end at 1: the stay at the goal fills the rest.
  std::string values, times;
  auto add = [&](const Vec2& p, double t) {
    absl::StrAppend(&values, values.empty() ? "" : ";", Num(f.X(p.x())), ",", Num(f.Y(p.y())));
    absl::StrAppend(&times, times.empty() ? "" : ";", absl::StrFormat("%.6f", t / duration));
  };
  if (r.times.front() > 0) add(r.points.front(), 0);
  for (size_t i = 0; i < r.points.size(); ++i) add(r.points[i], r.times[i] * o.seconds_per_s);
  add(r.points.back(), duration);
  absl::StrAppend(out, "<animateMotion class=\"fleet-motion\" dur=\"", Num(duration),
                  "s\" repeatCount=\"indefinite\" calcMode=\"linear\" keyTimes=\"", times,
                  "\" values=\"", values, "\"/></circle>\n");
}

}  // namespace

absl::StatusOr<std::string> RenderFleetSvg(const Map& map, absl::Span<const FleetSvgRobot> robots,
                                           const FleetSvgOptions& options) {
  if (absl::Status s = ValidateMap(map); !s.ok()) return s;
  if (options.size_px < 16 || options.size_px > 16384 || !(options.seconds_per_s > 0) ||
      !std::isfinite(options.seconds_per_s) || !(options.pause_s >= 0) ||
      !std::isfinite(options.pause_s)) {
    return absl::InvalidArgumentError(
        "fleet picture: size_px 16..16384, seconds_per_s > 0 and pause_s >= 0 (finite)");
  }
  double last = 0;
  for (size_t k = 0; k < robots.size(); ++k) {
    if (absl::Status s = CheckRobot(robots[k], k); !s.ok()) return s;
    last = std::max(last, robots[k].times.back());
  }
  Frame f;
  f.bounds = MapBounds(map);
  f.y_axis = options.y_axis;
  f.scale = options.size_px / std::max({f.bounds.Width(), f.bounds.Height(), 1e-12});
  const double w = std::ceil(f.bounds.Width() * f.scale + 2 * kPad);
  const double h = std::ceil(f.bounds.Height() * f.scale + kTitleH + kPad);
  // The animation's length: the latest arrival plus the pause (> 0).
  const double duration = std::max(last * options.seconds_per_s + options.pause_s, 1e-3);
  const std::string title = XmlEscape(options.title.empty() ? MapName(map) : options.title);

  std::string out;
  absl::StrAppend(&out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"", Num(w), "\" height=\"",
                  Num(h), "\" viewBox=\"0 0 ", Num(w), " ", Num(h),
                  "\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n<title>", title,
                  "</title>\n<rect class=\"background\" x=\"0\" y=\"0\" width=\"", Num(w),
                  "\" height=\"", Num(h), "\" fill=\"#ffffff\"/>\n");
  absl::StrAppend(&out, "<text class=\"fleet-clock\" x=\"", Num(kPad),
                  "\" y=\"17\" font-size=\"14\">", title, ": ", robots.size(), " robots, ",
                  Num(last), " s (animation ", Num(duration), " s, repeating)</text>\n");
  absl::StrAppend(&out, "<rect class=\"map-area\" x=\"", Num(kPad), "\" y=\"", Num(kTitleH),
                  "\" width=\"", Num(f.bounds.Width() * f.scale), "\" height=\"",
                  Num(f.bounds.Height() * f.scale), "\" fill=\"#ffffff\" stroke=\"#000000\"/>\n");
  AppendMap(map, f, &out);
  for (size_t k = 0; k < robots.size(); ++k) {
    AppendRobot(robots[k], kColors[k % std::size(kColors)], f, duration, options, &out);
  }
  absl::StrAppend(&out, "</svg>\n");
  return out;
}

}  // namespace dpnav
