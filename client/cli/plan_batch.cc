// dpnav plan-batch: plans every query of a scenario file on one map file.
// The output is a contract other tools rely on (README "Batch CLI"):
//   stdout: one JSON object per scenario line, in order;
//   stderr: one JSON line about the prepared map (and one-line errors).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/map_loading.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/map_edit.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace dpnav::cli {
namespace {

constexpr absl::string_view kName = "plan-batch";

const std::vector<FlagSpec>& Specs() {
  static const auto* specs = new std::vector<FlagSpec>{
      {"map", "FILE", "the map: .json (rectangle world), .map (MovingAI), .yaml (ROS)"},
      {"scen", "FILE", "the queries: a MovingAI .scen file"},
      {"planner", "P", "dp_plus (default), dp, skeleton or visibility"},
      {"robot-radius", "R", "robot radius in world units (default 0)"},
      {"window", "W", "DP window, odd, 1..15 (default 3)"},
      {"cell", "C", "DP cell size in world units (default: the planner's)"},
      {"limit", "N", "plan only the first N queries"},
      {"unknown-is-free", "", "ROS maps: unknown cells count as free (default: blocked)"},
      {"block", "X0,Y0,X1,Y1", "after preparing, block this box (repeatable; map coordinates)",
       true},
      {"clear", "X0,Y0,X1,Y1", "after preparing, clear this box (repeatable)", true},
      {"full", "", "prepare the edited map from scratch (the update's baseline)"},
  };
  return *specs;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav plan-batch --map FILE --scen FILE [--planner P] "
               "[--robot-radius R] [--window W] [--cell C] [--limit N] [--unknown-is-free]\n"
               "       [--block X0,Y0,X1,Y1]... [--clear X0,Y0,X1,Y1]... [--full]\n%s"
               "stdout: one JSON object per query; stderr: one JSON line about the map\n"
               "(with --block/--clear: prepare_ms is the base's, update_ms the edit's).\n"
               "exit: 0 when it ran (even if queries failed), 1 bad input, 2 bad flags.\n",
               FlagHelp(Specs()).c_str());
}

// "X0,Y0,X1,Y1" with X0 < X1, Y0 < Y1.
absl::StatusOr<Box> ParseBox(absl::string_view flag, absl::string_view text) {
  std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  double v[4] = {0, 0, 0, 0};
  bool ok = parts.size() == 4;
  for (size_t k = 0; ok && k < 4; ++k) {
    ok = absl::SimpleAtod(absl::StripAsciiWhitespace(parts[k]), &v[k]) && std::isfinite(v[k]);
  }
  if (!ok || !(v[0] < v[2]) || !(v[1] < v[3])) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--", flag, " wants X0,Y0,X1,Y1 (four finite numbers, X0 < X1, Y0 < Y1), got '", text,
        "'"));
  }
  return Box{Vec2(v[0], v[1]), Vec2(v[2], v[3])};
}

// Builds the corner graph `planner` uses, as the server does at registration.
void WarmCornerGraph(const PreparedMap& pm, PlannerKind planner) {
  if (planner == PlannerKind::kVisibility) {
    (void)pm.visibility();
  } else if (planner == PlannerKind::kDpPlus) {
    (void)pm.refinement_visibility();
  }
}

nlohmann::ordered_json PathJson(const Polyline& path) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const Vec2& p : path) arr.push_back({p.x(), p.y()});
  return arr;
}

}  // namespace

int RunPlanBatch(int argc, char** argv) {
  auto flags = ParsedFlags::Parse(argc, argv, 1, Specs());
  if (!flags.ok()) {
    return PrintError(kName, absl::StrCat(flags.status().message(), " (see --help)"), kExitUsage);
  }
  if (flags->help_requested()) {
    PrintUsage(stdout);
    return kExitOk;
  }
  // Flags first: a usage error should not wait for a big map to load.
  auto map_path = flags->GetRequired("map");
  if (!map_path.ok()) return PrintError(kName, map_path.status().message(), kExitUsage);
  auto scen_path = flags->GetRequired("scen");
  if (!scen_path.ok()) return PrintError(kName, scen_path.status().message(), kExitUsage);
  auto planner = ParsePlannerKind(flags->Get("planner").value_or("dp_plus"));
  if (!planner.ok()) return PrintError(kName, planner.status().message(), kExitUsage);
  auto radius = flags->GetDouble("robot-radius", 0);
  if (!radius.ok()) return PrintError(kName, radius.status().message(), kExitUsage);
  if (*radius < 0) return PrintError(kName, "--robot-radius must be >= 0", kExitUsage);
  auto window = flags->GetInt("window", 0);
  if (!window.ok()) return PrintError(kName, window.status().message(), kExitUsage);
  if (flags->Has("window") && (*window < 1 || *window > kMaxWindow || *window % 2 == 0)) {
    return PrintError(kName,
                      absl::StrCat("--window must be an odd integer in 1..", kMaxWindow, " (got ",
                                   *flags->Get("window"), ")"),
                      kExitUsage);
  }
  auto cell = flags->GetDouble("cell", 0);
  if (!cell.ok()) return PrintError(kName, cell.status().message(), kExitUsage);
  if (flags->Has("cell") && *cell <= 0) {
    return PrintError(kName, "--cell must be > 0", kExitUsage);
  }
  auto limit = flags->GetInt("limit", -1);
  if (!limit.ok()) return PrintError(kName, limit.status().message(), kExitUsage);
  if (flags->Has("limit") && *limit < 1) {
    return PrintError(kName, "--limit must be >= 1", kExitUsage);
  }

  MapEdit edit;
  for (const std::string& b : flags->GetAll("block")) {
    auto box = ParseBox("block", b);
    if (!box.ok()) return PrintError(kName, box.status().message(), kExitUsage);
    edit.block.push_back(*box);
  }
  for (const std::string& c : flags->GetAll("clear")) {
    auto box = ParseBox("clear", c);
    if (!box.ok()) return PrintError(kName, box.status().message(), kExitUsage);
    edit.clear.push_back(*box);
  }
  if (flags->Has("full") && edit.empty()) {
    return PrintError(kName, "--full needs --block or --clear", kExitUsage);
  }

  MapReadOptions read_opts;
  read_opts.unknown_is_free = flags->Has("unknown-is-free");
  auto format = MapFormatFromPath(*map_path);
  if (!format.ok()) return PrintError(kName, format.status(), kExitError);
  auto queries = ReadScenarioFile(*scen_path);
  if (!queries.ok()) return PrintError(kName, queries.status(), kExitError);
  PrepareOptions prep_opts;
  prep_opts.robot_radius = *radius;
  auto loaded = LoadPreparedMap(*map_path, read_opts, prep_opts);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);
  const Map* map = &loaded->map;
  const PreparedMap* base = loaded->prepared.get();
  WarmCornerGraph(*base, *planner);
  const PrepareStats st = base->stats();

  // The update: the edit applied to the map as read, then prepared the way
  // the server prepares a new version (MapRegistry::Update). That is a full
  // preparation today (the parent's data is not reused yet), so --full and
  // the update run the same pipeline; --full is the baseline to compare to.
  std::shared_ptr<const PreparedMap> edited_pm;
  Map edited_map;
  double update_ms = 0;
  if (!edit.empty()) {
    auto edited = ApplyMapEdit(loaded->map, edit);
    if (!edited.ok()) return PrintError(kName, edited.status(), kExitError);
    edited_map = *std::move(edited);
    const absl::Time t0 = absl::Now();
    auto prepared = PreparedMap::Create(edited_map, prep_opts);
    if (!prepared.ok()) return PrintError(kName, prepared.status(), kExitError);
    WarmCornerGraph(**prepared, *planner);
    update_ms = absl::ToDoubleMilliseconds(absl::Now() - t0);
    edited_pm = *std::move(prepared);
    map = &edited_map;
  }
  const PreparedMap& pm = edited_pm ? *edited_pm : *base;

  DpOptions dp;
  dp.window = static_cast<int>(*window);
  dp.cell_size = *cell;
  if (*planner == PlannerKind::kDp || *planner == PlannerKind::kDpPlus) {
    auto resolved = ResolveDpOptions(pm, *planner, dp);
    if (!resolved.ok()) return PrintError(kName, resolved.status(), kExitUsage);
  }

  // The corner graph the planner uses was built above, as the server builds
  // it at registration, not inside the first query: time_us is the query
  // alone and prepare_ms the whole preparation (of the base map).
  nlohmann::ordered_json info;
  info["map"] = MapName(*map);
  info["prepare_ms"] = st.prepare_ms;
  info["parts_ms"] = {{"inflate", st.inflate_ms},
                      {"raster", st.raster_ms},
                      {"skeleton", st.skeleton_ms},
                      {"corner_graph", st.corner_graph_ms}};
  info["bytes_held"] = st.bytes_held;
  info["corner_graph_bytes"] = st.corner_graph_bytes;
  info["raster"] = {st.raster_width, st.raster_height};
  info["skeleton_vertices"] = st.skeleton_vertices;
  info["skeleton_arcs"] = st.skeleton_arcs;
  if (*planner == PlannerKind::kVisibility) info["visibility_ms"] = st.corner_graph_ms;
  if (edited_pm) {
    const PrepareStats& es = edited_pm->stats();
    info["update_ms"] = update_ms;
    info["update_full"] = flags->Has("full");
    info["update_boxes"] = {{"block", edit.block.size()}, {"clear", edit.clear.size()}};
    info["update_parts_ms"] = {{"inflate", es.inflate_ms},
                               {"raster", es.raster_ms},
                               {"skeleton", es.skeleton_ms},
                               {"corner_graph", es.corner_graph_ms}};
  }
  WriteJsonLine(stderr, info);
  std::fflush(stderr);

  size_t n = queries->size();
  if (*limit > 0 && static_cast<size_t>(*limit) < n) n = static_cast<size_t>(*limit);
  for (size_t k = 0; k < n; ++k) {
    const auto [start, goal] = QueryPoints(*format, (*queries)[k]);
    PlanRequest req;
    req.start = start;
    req.goal = goal;
    req.planner = *planner;
    req.dp = dp;
    const PlanResult r = Plan(pm, req);
    nlohmann::ordered_json line;
    line["id"] = k;
    line["status"] = std::string(PlanOutcomeName(r.outcome));
    if (r.ok()) {
      line["length"] = r.length;
      line["path"] = PathJson(r.path);
      line["time_us"] = r.total_us;
      line["initial_length"] = r.initial_length;
    } else {
      line["message"] = r.message;
      line["time_us"] = r.total_us;
    }
    WriteJsonLine(stdout, line);
  }
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
