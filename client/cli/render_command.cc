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
#include "core/planning/status_macros.h"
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
  Vec2 start{0, 0};
  Vec2 goal{0, 0};
};

// The render flags, checked before any map is loaded (a usage error should
// not wait for a big map).
struct RenderFlags {
  std::string map_path;
  std::string out_path;
  std::optional<std::string> png_path;
  int64_t id = 0;
  bool has_from_to = false;  // --from/--to given (--scen is read later).
  Query from_to;
  std::vector<PlannerKind> planners;
  double radius = 0;
  int64_t window = 0;
  double cell = 0;
  double raster_resolution = 0;
  int64_t size = 1000;
  std::optional<int> thinning;  // -1: the final image.
  MapFormat format = MapFormat::kRectWorldJson;
};

// Every error is a usage error.
absl::StatusOr<RenderFlags> ParseRenderFlags(const ParsedFlags& flags) {
  RenderFlags f;
  DPNAV_ASSIGN_OR_RETURN(f.map_path, flags.GetRequired("map"));
  DPNAV_ASSIGN_OR_RETURN(f.out_path, flags.GetRequired("out"));
  f.png_path = flags.Get("png");
  if (f.png_path && f.png_path->empty()) return absl::InvalidArgumentError("--png is empty");
  if (flags.Has("scen") && (flags.Has("from") || flags.Has("to"))) {
    return absl::InvalidArgumentError("give either --scen or --from/--to, not both");
  }
  if (flags.Has("from") != flags.Has("to")) {
    return absl::InvalidArgumentError("--from and --to go together");
  }
  if (flags.Has("id") && !flags.Has("scen")) return absl::InvalidArgumentError("--id needs --scen");
  DPNAV_ASSIGN_OR_RETURN(f.id, flags.GetInt("id", 0));
  if (f.id < 0) return absl::InvalidArgumentError("--id must be >= 0");
  if (flags.Has("from")) {
    DPNAV_ASSIGN_OR_RETURN(const Vec2 from, ParsePoint("from", *flags.Get("from")));
    DPNAV_ASSIGN_OR_RETURN(const Vec2 to, ParsePoint("to", *flags.Get("to")));
    f.has_from_to = true;
    f.from_to = Query{from, to};
  }
  DPNAV_ASSIGN_OR_RETURN(f.planners, ParsePlanners(flags.Get("planner").value_or("dp,dp_plus")));
  DPNAV_ASSIGN_OR_RETURN(f.radius, flags.GetDouble("robot-radius", 0));
  if (f.radius < 0) return absl::InvalidArgumentError("--robot-radius must be >= 0");
  DPNAV_ASSIGN_OR_RETURN(f.window, flags.GetInt("window", 0));
  if (flags.Has("window") && (f.window < 1 || f.window > kMaxWindow || f.window % 2 == 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--window must be an odd integer in 1..", kMaxWindow));
  }
  DPNAV_ASSIGN_OR_RETURN(f.cell, flags.GetDouble("cell", 0));
  if (flags.Has("cell") && f.cell <= 0) return absl::InvalidArgumentError("--cell must be > 0");
  DPNAV_ASSIGN_OR_RETURN(f.raster_resolution, flags.GetDouble("raster-resolution", 0));
  if (flags.Has("raster-resolution") && f.raster_resolution <= 0) {
    return absl::InvalidArgumentError("--raster-resolution must be > 0");
  }
  DPNAV_ASSIGN_OR_RETURN(f.size, flags.GetInt("size", 1000));
  if (f.size < 16 || f.size > 16384) {
    return absl::InvalidArgumentError("--size must be between 16 and 16384");
  }
  if (auto t = flags.Get("thinning")) {
    int64_t n = 0;
    if (*t == "final") {
      f.thinning = -1;
    } else if (absl::SimpleAtoi(*t, &n) && n >= 0 && n <= 1000000) {
      f.thinning = static_cast<int>(n);
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat("--thinning: '", *t, "' is not a count or 'final'"));
    }
  }
  DPNAV_ASSIGN_OR_RETURN(f.format, MapFormatFromPath(f.map_path));
  return f;
}

// The thinning image part-way (paper Fig. 3 b, c) as a raster layer of
// *input; *snapshot holds the image the layer points to.
absl::Status AddThinningLayer(const PreparedMap& pm, int thinning,
                              std::optional<ThinningSnapshot>* snapshot, RenderInput* input) {
  DPNAV_ASSIGN_OR_RETURN(const Raster raster,
                         RasterizeMap(pm.map(), pm.options().raster_resolution));
  DPNAV_ASSIGN_OR_RETURN(*snapshot, ThinningAfter(raster, thinning));
  std::string label =
      thinning == 0
          ? absl::StrCat("free space raster, ", raster.width, " x ", raster.height, " cells")
          : absl::StrCat("thinning image after ", (*snapshot)->iterations, " Zhang-Suen iterations",
                         (*snapshot)->finished ? " (final)" : "");
  input->rasters.push_back({&(*snapshot)->image, label, "#9ecae1", 1.0});
  return absl::OkStatus();
}

// What the JSON line says about the planned paths.
void AddPathsInfo(const PicturePaths& paths, nlohmann::ordered_json* info) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const RenderPath& p : paths.paths) {
    arr.push_back(
        {{"label", p.label}, {"length", PathLength(p.points)}, {"points", p.points.size()}});
  }
  (*info)["paths"] = std::move(arr);
  (*info)["iterations"] = paths.iterations.size();
  if (!paths.iterations.empty()) {
    nlohmann::ordered_json lens = nlohmann::ordered_json::array();
    for (const Polyline& it : paths.iterations) lens.push_back(PathLength(it));
    (*info)["iteration_lengths"] = std::move(lens);
  }
  if (!paths.notes.empty()) (*info)["notes"] = paths.notes;
}

// The paths `req` asks for, planned and drawn, and described in *info.
absl::Status AddPlannedPaths(const PreparedMap& pm, const PictureRequest& req, RenderInput* input,
                             nlohmann::ordered_json* info) {
  DPNAV_ASSIGN_OR_RETURN(const PicturePaths planned, PlanPicturePaths(pm, req));
  input->paths = planned.paths;
  input->iterations = planned.iterations;
  input->notes = planned.notes;
  input->start = req.start;
  input->goal = req.goal;
  AddPathsInfo(planned, info);
  return absl::OkStatus();
}

// What the JSON line says about the map and the picture.
nlohmann::ordered_json PictureInfo(const PreparedMap& pm, const Map& map,
                                   const std::string& out_path, const std::string& units) {
  nlohmann::ordered_json info;
  info["map"] = MapName(map);
  info["out"] = out_path;
  info["units"] = units;
  info["skeleton_vertices"] = pm.skeleton().num_vertices();
  info["skeleton_arcs"] = pm.skeleton().num_arcs();
  return info;
}

RenderOptions PictureOptions(const ParsedFlags& flags, const RenderFlags& f) {
  RenderOptions options;
  options.size_px = static_cast<int>(f.size);
  options.y_axis = f.format == MapFormat::kMovingAi ? YAxis::kDown : YAxis::kUp;
  options.draw_skeleton = !flags.Has("no-skeleton");
  options.draw_skeleton_vertices = !flags.Has("no-vertices");
  options.units = flags.Get("units").value_or(
      f.format == MapFormat::kRectWorldJson ? "mm"
                                            : (f.format == MapFormat::kRosYaml ? "m" : "cells"));
  return options;
}

// The SVG written, and the PNG when asked for.
absl::Status WritePicture(const RenderInput& input, const RenderOptions& options,
                          const RenderFlags& f, nlohmann::ordered_json* info) {
  DPNAV_ASSIGN_OR_RETURN(const std::string svg, RenderSvg(input, options));
  DPNAV_RETURN_IF_ERROR(WriteFileBytes(f.out_path, svg));
  (*info)["svg_bytes"] = svg.size();
  if (f.png_path) {
    DPNAV_RETURN_IF_ERROR(ConvertSvgFileToPng(f.out_path, *f.png_path));
    (*info)["png"] = *f.png_path;
  }
  return absl::OkStatus();
}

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
  absl::StatusOr<RenderFlags> parsed = ParseRenderFlags(*flags);
  if (!parsed.ok()) return PrintError(kName, parsed.status().message(), kExitUsage);
  const RenderFlags& f = *parsed;

  // Inputs.
  MapReadOptions read_opts;
  read_opts.unknown_is_free = flags->Has("unknown-is-free");
  std::optional<Query> query;
  if (f.has_from_to) query = f.from_to;
  if (flags->Has("scen")) {
    auto queries = ReadScenarioFile(*flags->Get("scen"));
    if (!queries.ok()) return PrintError(kName, queries.status(), kExitError);
    if (static_cast<size_t>(f.id) >= queries->size()) {
      return PrintError(
          kName,
          absl::StrCat("--id ", f.id, " is past the scenario's ", queries->size(), " queries"),
          kExitError);
    }
    const auto [start, goal] = QueryPoints(f.format, (*queries)[f.id]);
    query = Query{start, goal};
  }
  PrepareOptions prep_opts;
  prep_opts.robot_radius = f.radius;
  prep_opts.raster_resolution = f.raster_resolution;
  auto loaded = LoadPreparedMap(f.map_path, read_opts, prep_opts);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);
  const Map* map = &loaded->map;
  const PreparedMap& pm = *loaded->prepared;

  const RenderOptions options = PictureOptions(*flags, f);
  RenderInput input = RenderInputFor(pm);
  if (f.radius > 0) input.original_map = map;
  input.title = flags->Get("title").value_or("");
  std::optional<ThinningSnapshot> snapshot;
  if (f.thinning) {
    if (absl::Status s = AddThinningLayer(pm, *f.thinning, &snapshot, &input); !s.ok()) {
      return PrintError(kName, s, kExitError);
    }
  }

  nlohmann::ordered_json info = PictureInfo(pm, *map, f.out_path, options.units);
  if (snapshot) info["thinning_iterations"] = snapshot->iterations;

  if (query) {
    PictureRequest req;
    req.start = query->start;
    req.goal = query->goal;
    req.planners = f.planners;
    req.dp.window = static_cast<int>(f.window);
    req.dp.cell_size = f.cell;
    req.iterations = flags->Has("iterations");
    req.units = options.units;
    if (absl::Status s = AddPlannedPaths(pm, req, &input, &info); !s.ok()) {
      return PrintError(kName, s, kExitUsage);
    }
  } else if (flags->Has("iterations")) {
    return PrintError(kName, "--iterations needs a query (--scen or --from/--to)", kExitUsage);
  }

  if (absl::Status s = WritePicture(input, options, f, &info); !s.ok()) {
    return PrintError(kName, s, kExitError);
  }
  WriteJsonLine(stdout, info);
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
