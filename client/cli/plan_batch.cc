// dpnav plan-batch: plans every query of a scenario file on one map file.
// The output is a contract other tools rely on (README "Batch CLI"):
//   stdout: one JSON object per scenario line, in order;
//   stderr: one JSON line about the prepared map (and one-line errors).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/cli/args.h"
#include "client/cli/box_flag.h"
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

// The command's flags, checked before any file is read (a usage error should
// not wait for a big map to load). Every error is a usage error.
struct BatchSettings {
  std::string map_path;
  std::string scen_path;
  PlannerKind planner = PlannerKind::kDpPlus;
  PrepareOptions prepare;
  DpOptions dp;
  int64_t limit = -1;
  MapEdit edit;
  bool full = false;
  bool unknown_is_free = false;
};

absl::Status CheckDpFlags(const ParsedFlags& flags, BatchSettings* s) {
  auto window = flags.GetInt("window", 0);
  if (!window.ok()) return window.status();
  if (flags.Has("window") && (*window < 1 || *window > kMaxWindow || *window % 2 == 0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--window must be an odd integer in 1..", kMaxWindow, " (got ", *flags.Get("window"), ")"));
  }
  auto cell = flags.GetDouble("cell", 0);
  if (!cell.ok()) return cell.status();
  if (flags.Has("cell") && *cell <= 0) return absl::InvalidArgumentError("--cell must be > 0");
  s->dp.window = static_cast<int>(*window);
  s->dp.cell_size = *cell;
  return absl::OkStatus();
}

absl::Status ParseEditFlags(const ParsedFlags& flags, BatchSettings* s) {
  for (const std::string& b : flags.GetAll("block")) {
    auto box = ParseBoxFlag("block", b);
    if (!box.ok()) return box.status();
    s->edit.block.push_back(*box);
  }
  for (const std::string& c : flags.GetAll("clear")) {
    auto box = ParseBoxFlag("clear", c);
    if (!box.ok()) return box.status();
    s->edit.clear.push_back(*box);
  }
  s->full = flags.Has("full");
  if (s->full && s->edit.empty()) {
    return absl::InvalidArgumentError("--full needs --block or --clear");
  }
  return absl::OkStatus();
}

absl::StatusOr<BatchSettings> ParseSettings(const ParsedFlags& flags) {
  BatchSettings s;
  auto map_path = flags.GetRequired("map");
  if (!map_path.ok()) return map_path.status();
  s.map_path = *map_path;
  auto scen_path = flags.GetRequired("scen");
  if (!scen_path.ok()) return scen_path.status();
  s.scen_path = *scen_path;
  auto planner = ParsePlannerKind(flags.Get("planner").value_or("dp_plus"));
  if (!planner.ok()) return planner.status();
  s.planner = *planner;
  auto radius = flags.GetDouble("robot-radius", 0);
  if (!radius.ok()) return radius.status();
  if (*radius < 0) return absl::InvalidArgumentError("--robot-radius must be >= 0");
  s.prepare.robot_radius = *radius;
  if (absl::Status dp = CheckDpFlags(flags, &s); !dp.ok()) return dp;
  auto limit = flags.GetInt("limit", -1);
  if (!limit.ok()) return limit.status();
  if (flags.Has("limit") && *limit < 1) return absl::InvalidArgumentError("--limit must be >= 1");
  s.limit = *limit;
  if (absl::Status edit = ParseEditFlags(flags, &s); !edit.ok()) return edit;
  s.unknown_is_free = flags.Has("unknown-is-free");
  return s;
}

// The update: the edit applied to the map as read, then prepared the way the
// server prepares a new version (MapRegistry::Update): derived from the
// base's preparation (PreparedMap::CreateVersion). --full prepares the edited
// map from scratch instead, the baseline to compare to.
struct UpdatedMap {
  Map map;
  std::shared_ptr<const PreparedMap> prepared;
  double update_ms = 0;
};

absl::StatusOr<UpdatedMap> PrepareUpdate(const Map& base, const PreparedMap& base_prepared,
                                         const BatchSettings& s) {
  auto edited = ApplyMapEdit(base, s.edit);
  if (!edited.ok()) return edited.status();
  UpdatedMap out;
  out.map = *std::move(edited);
  const absl::Time t0 = absl::Now();
  auto prepared = s.full ? PreparedMap::Create(out.map, s.prepare)
                         : PreparedMap::CreateVersion(base_prepared, out.map, s.edit);
  if (!prepared.ok()) return prepared.status();
  WarmCornerGraph(**prepared, s.planner);
  out.update_ms = absl::ToDoubleMilliseconds(absl::Now() - t0);
  out.prepared = *std::move(prepared);
  return out;
}

nlohmann::ordered_json PartsJson(const PrepareStats& st) {
  return {{"inflate", st.inflate_ms},
          {"raster", st.raster_ms},
          {"skeleton", st.skeleton_ms},
          {"corner_graph", st.corner_graph_ms}};
}

// The stderr line about the prepared map. The corner graph the planner uses
// was built before, as the server builds it at registration, not inside the
// first query: time_us is the query alone and prepare_ms the whole
// preparation (of the base map).
nlohmann::ordered_json PreparationJson(const Map& map, const PrepareStats& st,
                                       const BatchSettings& s, const UpdatedMap* update) {
  nlohmann::ordered_json info;
  info["map"] = MapName(map);
  info["prepare_ms"] = st.prepare_ms;
  info["parts_ms"] = PartsJson(st);
  info["bytes_held"] = st.bytes_held;
  info["corner_graph_bytes"] = st.corner_graph_bytes;
  info["raster"] = {st.raster_width, st.raster_height};
  info["skeleton_vertices"] = st.skeleton_vertices;
  info["skeleton_arcs"] = st.skeleton_arcs;
  if (s.planner == PlannerKind::kVisibility) info["visibility_ms"] = st.corner_graph_ms;
  if (update != nullptr) {
    info["update_ms"] = update->update_ms;
    info["update_full"] = s.full;
    info["update_boxes"] = {{"block", s.edit.block.size()}, {"clear", s.edit.clear.size()}};
    info["update_parts_ms"] = PartsJson(update->prepared->stats());
    // A version shares nothing with its parent yet: this is what it adds.
    info["update_bytes_held"] = update->prepared->stats().bytes_held;
  }
  return info;
}

nlohmann::ordered_json QueryJson(size_t id, const PlanResult& r) {
  nlohmann::ordered_json line;
  line["id"] = id;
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
  return line;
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
  auto settings = ParseSettings(*flags);
  if (!settings.ok()) return PrintError(kName, settings.status().message(), kExitUsage);
  const BatchSettings& s = *settings;

  MapReadOptions read_opts;
  read_opts.unknown_is_free = s.unknown_is_free;
  auto format = MapFormatFromPath(s.map_path);
  if (!format.ok()) return PrintError(kName, format.status(), kExitError);
  auto queries = ReadScenarioFile(s.scen_path);
  if (!queries.ok()) return PrintError(kName, queries.status(), kExitError);
  auto loaded = LoadPreparedMap(s.map_path, read_opts, s.prepare);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);
  WarmCornerGraph(*loaded->prepared, s.planner);
  const PrepareStats st = loaded->prepared->stats();

  std::optional<UpdatedMap> update;
  if (!s.edit.empty()) {
    auto prepared = PrepareUpdate(loaded->map, *loaded->prepared, s);
    if (!prepared.ok()) return PrintError(kName, prepared.status(), kExitError);
    update = *std::move(prepared);
  }
  const Map& map = update ? update->map : loaded->map;
  const PreparedMap& pm = update ? *update->prepared : *loaded->prepared;

  DpOptions dp = s.dp;
  if (s.planner == PlannerKind::kDp || s.planner == PlannerKind::kDpPlus) {
    auto resolved = ResolveDpOptions(pm, s.planner, dp);
    if (!resolved.ok()) return PrintError(kName, resolved.status(), kExitUsage);
  }
  WriteJsonLine(stderr, PreparationJson(map, st, s, update ? &*update : nullptr));
  std::fflush(stderr);

  size_t n = queries->size();
  if (s.limit > 0 && static_cast<size_t>(s.limit) < n) n = static_cast<size_t>(s.limit);
  for (size_t k = 0; k < n; ++k) {
    const auto [start, goal] = QueryPoints(*format, (*queries)[k]);
    PlanRequest req;
    req.start = start;
    req.goal = goal;
    req.planner = s.planner;
    req.dp = dp;
    WriteJsonLine(stdout, QueryJson(k, Plan(pm, req)));
  }
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
