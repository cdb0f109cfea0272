// dpnav render: see render_command.h. stdout gets one JSON line describing
// what was drawn (paths and lengths); errors are one line on stderr.
#include "client/cli/render_command.h"

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/map_loading.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "core/planning/raster.h"
#include "core/render/render.h"
#include "core/render/render_plan.h"
#include "core/render/render_png.h"
#include "core/render/render_thinning.h"

namespace dpnav::cli {
namespace {

constexpr absl::string_view kName = "render";

const std::vector<FlagSpec>& Specs() {
  static const auto* specs = new std::vector<FlagSpec>{
      {"map", "FILE", "the map: .json (rectangle world), .map (MovingAI), .yaml (ROS)"},
      {"scen", "FILE", "take the query from a MovingAI .scen file ..."},
      {"id", "K", "... its K-th query, from 0 (default 0)"},
      {"from", "X,Y", "or give the start ..."},
      {"to", "X,Y", "... and the goal, in world coordinates"},
      {"planner", "P[,P]",
       "planners drawn after the skeleton path: dp_plus, dp, visibility "
       "(default dp,dp_plus)"},
      {"robot-radius", "R", "robot radius in world units (default 0)"},
      {"window", "W", "DP window, odd, 1..15 (default 3)"},
      {"cell", "C", "DP cell size in world units (default: the planner's)"},
      {"raster-resolution", "S", "raster cell of rectangle worlds (default: 1024 cells)"},
      {"unknown-is-free", "", "ROS maps: unknown cells count as free"},
      {"out", "FILE.svg", "the picture"},
      {"png", "FILE.png", "also a PNG (needs rsvg-convert, Debian librsvg2-bin)"},
      {"no-skeleton", "", "do not draw the skeleton graph"},
      {"no-vertices", "", "draw the skeleton's arcs but not its vertices"},
      {"iterations", "", "draw the paper's DP iterations from the skeleton path"},
      {"thinning", "N|final", "draw the thinning image after N Zhang-Suen iterations"},
      {"size", "PX", "longer side of the map area in pixels (default 1000)"},
      {"units", "U",
       "length unit in the legend (default: mm for .json, m for .yaml, "
       "cells for .map)"},
      {"title", "TEXT", "the picture's title (default: the map's name)"},
  };
  return *specs;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav render --map FILE [--scen FILE [--id K] | --from X,Y --to X,Y]\n"
               "         [--planner P[,P...]] [--robot-radius R] --out FILE.svg [--png FILE.png]\n"
               "         [--no-skeleton] [--iterations] [--thinning N|final] [flags]\n%s"
               "Draws the map, its skeleton graph, the skeleton (initial) path and each\n"
               "planner's path with lengths in a legend. MovingAI maps are drawn y down\n"
               "(as the file), others y up. stdout: one JSON line about the picture.\n"
               "exit: 0 ok, 1 bad input or failure, 2 bad flags.\n",
               FlagHelp(Specs()).c_str());
}

absl::StatusOr<Vec2> ParsePoint(absl::string_view flag, absl::string_view text) {
  std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  double x = 0, y = 0;
  if (parts.size() != 2 || !absl::SimpleAtod(parts[0], &x) || !absl::SimpleAtod(parts[1], &y) ||
      !std::isfinite(x) || !std::isfinite(y)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, ": '", text, "' is not X,Y (two finite numbers)"));
  }
  return Vec2(x, y);
}

absl::StatusOr<std::vector<PlannerKind>> ParsePlanners(absl::string_view text) {
  std::vector<PlannerKind> out;
  for (absl::string_view name : absl::StrSplit(text, ',', absl::SkipEmpty())) {
    auto kind = ParsePlannerKind(name);
    if (!kind.ok()) return kind.status();
    out.push_back(*kind);
  }
  if (out.empty()) return absl::InvalidArgumentError("--planner: no planner named");
  return out;
}

struct Query {
  Vec2 start;
  Vec2 goal;
};

}  // namespace

int RunRender(int argc, char** argv) {
  auto flags = ParsedFlags::Parse(argc, argv, 1, Specs());
  if (!flags.ok()) {
    PrintUsage(stderr);
    return PrintError(kName, absl::StrCat(flags.status().message(), " (see --help)"), kExitUsage);
  }
  if (flags->help_requested()) {
    PrintUsage(stdout);
    return kExitOk;
  }
  // Flags first: a usage error should not wait for a big map to load.
  auto map_path = flags->GetRequired("map");
  if (!map_path.ok()) return PrintError(kName, map_path.status().message(), kExitUsage);
  auto out_path = flags->GetRequired("out");
  if (!out_path.ok()) return PrintError(kName, out_path.status().message(), kExitUsage);
  const std::optional<std::string> png_path = flags->Get("png");
  if (png_path && png_path->empty()) return PrintError(kName, "--png is empty", kExitUsage);
  if (flags->Has("scen") && (flags->Has("from") || flags->Has("to"))) {
    return PrintError(kName, "give either --scen or --from/--to, not both", kExitUsage);
  }
  if (flags->Has("from") != flags->Has("to")) {
    return PrintError(kName, "--from and --to go together", kExitUsage);
  }
  if (flags->Has("id") && !flags->Has("scen")) {
    return PrintError(kName, "--id needs --scen", kExitUsage);
  }
  auto id = flags->GetInt("id", 0);
  if (!id.ok()) return PrintError(kName, id.status().message(), kExitUsage);
  if (*id < 0) return PrintError(kName, "--id must be >= 0", kExitUsage);
  std::optional<Query> query;
  if (flags->Has("from")) {
    auto from = ParsePoint("from", *flags->Get("from"));
    if (!from.ok()) return PrintError(kName, from.status().message(), kExitUsage);
    auto to = ParsePoint("to", *flags->Get("to"));
    if (!to.ok()) return PrintError(kName, to.status().message(), kExitUsage);
    query = Query{*from, *to};
  }
  auto planners = ParsePlanners(flags->Get("planner").value_or("dp,dp_plus"));
  if (!planners.ok()) return PrintError(kName, planners.status().message(), kExitUsage);
  auto radius = flags->GetDouble("robot-radius", 0);
  if (!radius.ok()) return PrintError(kName, radius.status().message(), kExitUsage);
  if (*radius < 0) return PrintError(kName, "--robot-radius must be >= 0", kExitUsage);
  auto window = flags->GetInt("window", 0);
  if (!window.ok()) return PrintError(kName, window.status().message(), kExitUsage);
  if (flags->Has("window") && (*window < 1 || *window > kMaxWindow || *window % 2 == 0)) {
    return PrintError(kName, absl::StrCat("--window must be an odd integer in 1..", kMaxWindow),
                      kExitUsage);
  }
  auto cell = flags->GetDouble("cell", 0);
  if (!cell.ok()) return PrintError(kName, cell.status().message(), kExitUsage);
  if (flags->Has("cell") && *cell <= 0) return PrintError(kName, "--cell must be > 0", kExitUsage);
  auto raster_res = flags->GetDouble("raster-resolution", 0);
  if (!raster_res.ok()) return PrintError(kName, raster_res.status().message(), kExitUsage);
  if (flags->Has("raster-resolution") && *raster_res <= 0) {
    return PrintError(kName, "--raster-resolution must be > 0", kExitUsage);
  }
  auto size = flags->GetInt("size", 1000);
  if (!size.ok()) return PrintError(kName, size.status().message(), kExitUsage);
  if (*size < 16 || *size > 16384) {
    return PrintError(kName, "--size must be between 16 and 16384", kExitUsage);
  }
  std::optional<int> thinning;
  if (auto t = flags->Get("thinning")) {
    int64_t n = 0;
    if (*t == "final") {
      thinning = -1;
    } else if (absl::SimpleAtoi(*t, &n) && n >= 0 && n <= 1000000) {
      thinning = static_cast<int>(n);
    } else {
      return PrintError(kName, absl::StrCat("--thinning: '", *t, "' is not a count or 'final'"),
                        kExitUsage);
    }
  }
  auto format = MapFormatFromPath(*map_path);
  if (!format.ok()) return PrintError(kName, format.status().message(), kExitUsage);

  // Inputs.
  MapReadOptions read_opts;
  read_opts.unknown_is_free = flags->Has("unknown-is-free");
  if (flags->Has("scen")) {
    auto queries = ReadScenarioFile(*flags->Get("scen"));
    if (!queries.ok()) return PrintError(kName, queries.status(), kExitError);
    if (static_cast<size_t>(*id) >= queries->size()) {
      return PrintError(
          kName,
          absl::StrCat("--id ", *id, " is past the scenario's ", queries->size(), " queries"),
          kExitError);
    }
    const auto [start, goal] = QueryPoints(*format, (*queries)[*id]);
    query = Query{start, goal};
  }
  PrepareOptions prep_opts;
  prep_opts.robot_radius = *radius;
  prep_opts.raster_resolution = *raster_res;
  auto loaded = LoadPreparedMap(*map_path, read_opts, prep_opts);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);
  const Map* map = &loaded->map;
  const PreparedMap& pm = *loaded->prepared;

  RenderOptions options;
  options.size_px = static_cast<int>(*size);
  options.y_axis = *format == MapFormat::kMovingAi ? YAxis::kDown : YAxis::kUp;
  options.draw_skeleton = !flags->Has("no-skeleton");
  options.draw_skeleton_vertices = !flags->Has("no-vertices");
  options.units = flags->Get("units").value_or(
      *format == MapFormat::kRectWorldJson ? "mm"
                                           : (*format == MapFormat::kRosYaml ? "m" : "cells"));

  RenderInput input = RenderInputFor(pm);
  if (*radius > 0) input.original_map = map;
  input.title = flags->Get("title").value_or("");

  // The thinning image part-way (paper Fig. 3 b, c).
  std::optional<ThinningSnapshot> snapshot;
  if (thinning) {
    auto raster = RasterizeMap(pm.map(), pm.options().raster_resolution);
    if (!raster.ok()) return PrintError(kName, raster.status(), kExitError);
    auto snap = ThinningAfter(*raster, *thinning);
    if (!snap.ok()) return PrintError(kName, snap.status(), kExitError);
    snapshot = std::move(*snap);
    std::string label =
        *thinning == 0
            ? absl::StrCat("free space raster, ", raster->width, " x ", raster->height, " cells")
            : absl::StrCat("thinning image after ", snapshot->iterations, " Zhang-Suen iterations",
                           snapshot->finished ? " (final)" : "");
    input.rasters.push_back({&snapshot->image, label, "#9ecae1", 1.0});
  }

  nlohmann::ordered_json info;
  info["map"] = MapName(*map);
  info["out"] = *out_path;
  info["units"] = options.units;
  info["skeleton_vertices"] = pm.skeleton().num_vertices();
  info["skeleton_arcs"] = pm.skeleton().num_arcs();
  if (snapshot) info["thinning_iterations"] = snapshot->iterations;

  PicturePaths paths;
  if (query) {
    PictureRequest req;
    req.start = query->start;
    req.goal = query->goal;
    req.planners = *planners;
    req.dp.window = static_cast<int>(*window);
    req.dp.cell_size = *cell;
    req.iterations = flags->Has("iterations");
    req.units = options.units;
    auto planned = PlanPicturePaths(pm, req);
    if (!planned.ok()) return PrintError(kName, planned.status(), kExitUsage);
    paths = std::move(*planned);
    input.paths = paths.paths;
    input.iterations = paths.iterations;
    input.notes = paths.notes;
    input.start = query->start;
    input.goal = query->goal;
    nlohmann::ordered_json arr = nlohmann::ordered_json::array();
    for (const RenderPath& p : paths.paths) {
      arr.push_back(
          {{"label", p.label}, {"length", PathLength(p.points)}, {"points", p.points.size()}});
    }
    info["paths"] = std::move(arr);
    info["iterations"] = paths.iterations.size();
    if (!paths.iterations.empty()) {
      nlohmann::ordered_json lens = nlohmann::ordered_json::array();
      for (const Polyline& it : paths.iterations) lens.push_back(PathLength(it));
      info["iteration_lengths"] = std::move(lens);
    }
    if (!paths.notes.empty()) info["notes"] = paths.notes;
  } else if (flags->Has("iterations")) {
    return PrintError(kName, "--iterations needs a query (--scen or --from/--to)", kExitUsage);
  }

  auto svg = RenderSvg(input, options);
  if (!svg.ok()) return PrintError(kName, svg.status(), kExitError);
  if (absl::Status s = WriteFileBytes(*out_path, *svg); !s.ok()) {
    return PrintError(kName, s, kExitError);
  }
  info["svg_bytes"] = svg->size();
  if (png_path) {
    if (absl::Status s = ConvertSvgFileToPng(*out_path, *png_path); !s.ok()) {
      return PrintError(kName, s, kExitError);
    }
    info["png"] = *png_path;
  }
  WriteJsonLine(stdout, info);
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
