// dpnav plan-tours: plans waypoint tours on one map file, one tour a line.
//   --tours FILE holds JSON lines
//     {"id":k,"start":[x,y],"goal":[x,y],"via":[[x,y,r],...]}
//   (r = the waypoint's allowed deviation, a disc; 0 = pass through the point;
//   [x,y,rx,ry] an axis-aligned ellipse), in the map's query coordinates
//   (cell indices for MovingAI maps, as in .scen files; world units otherwise).
//   stdout: one JSON line a tour, in order:
//     {"id":k,"status":"OK","length":L,"path":[[x,y],...],"reached":n,
//      "min_clearance":c,"time_us":t}
//   (n = waypoints reached in order; an unreachable tour's path ends at the
//   last one reached; a failed tour adds "message"). With --min-clearance C
//   the line adds "clearance_fallback":b,"fallbacks":[{"from":[x,y],
//   "to":[x,y],"clearance":c},...]: the tour is planned on the map grown by
//   C, else the tour on the map itself is stitched passage by passage
//   (PlanTourWithClearance); each fallback is a stretch that keeps only c < C
//   (b: there is one), in the same query coordinates as the path.
//   stderr: one JSON line about the prepared map (and one-line errors).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/map_loading.h"
#include "core/io/map_io.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/clearance_tour.h"
#include "core/planning/path_clearance.h"
#include "core/planning/prepared_map.h"
#include "core/planning/tour.h"

namespace dpnav::cli {
namespace {

constexpr absl::string_view kName = "plan-tours";
// A tours file line longer than this is rejected (a tour of
// kMaxTourWaypoints waypoints needs far less).
constexpr size_t kMaxLineBytes = 1 << 20;

const std::vector<FlagSpec>& Specs() {
  static const auto* specs = new std::vector<FlagSpec>{
      {"map", "FILE", "the map: .json (rectangle world), .map (MovingAI), .yaml (ROS)"},
      {"tours", "FILE", "the tours: JSON lines {\"id\",\"start\",\"goal\",\"via\"}"},
      {"planner", "P",
       "dp_plus or visibility: the joint exact search (default dp_plus); skeleton or dp: "
       "each leg alone through the regions' centres"},
      {"min-clearance", "C",
       "keep at least C from obstacles and the border: plan on the map grown by C; where the "
       "tour needs a narrower passage, only that passage keeps less (listed in \"fallbacks\")"},
      {"robot-radius", "R", "robot radius in world units (default 0)"},
      {"limit", "N", "plan only the first N tours"},
      {"unknown-is-free", "", "ROS maps: unknown cells count as free (default: blocked)"},
  };
  return *specs;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav plan-tours --map FILE --tours FILE [--planner P] "
               "[--min-clearance C] [--robot-radius R] [--limit N] [--unknown-is-free]\n%s"
               "stdout: one JSON object per tour; stderr: one JSON line about the map.\n"
               "exit: 0 when it ran (even if tours failed), 1 bad input, 2 bad flags.\n",
               FlagHelp(Specs()).c_str());
}

struct ParsedTour {
  nlohmann::json id;
  TourRequest request;
};

absl::StatusOr<Vec2> ReadPoint(const nlohmann::json& j, const Vec2& offset) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) {
    return absl::InvalidArgumentError("a point must be [x, y]");
  }
  return Vec2(j[0].get<double>(), j[1].get<double>()) + offset;
}

absl::StatusOr<DeviationRegion> ReadWaypoint(const nlohmann::json& j, const Vec2& offset) {
  if (!j.is_array() || j.size() < 2 || j.size() > 4) {
    return absl::InvalidArgumentError("a waypoint must be [x, y], [x, y, r] or [x, y, rx, ry]");
  }
  for (const auto& v : j) {
    if (!v.is_number()) return absl::InvalidArgumentError("waypoint values must be numbers");
  }
  DeviationRegion r;
  r.centre = Vec2(j[0].get<double>(), j[1].get<double>()) + offset;
  if (j.size() >= 3) r.rx = r.ry = j[2].get<double>();
  if (j.size() == 4) r.ry = j[3].get<double>();
  return r;
}

absl::StatusOr<ParsedTour> ParseTour(const std::string& line, const Vec2& offset) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return absl::InvalidArgumentError("not a JSON object");
  }
  ParsedTour t;
  if (j.contains("id")) t.id = j["id"];
  if (!j.contains("start") || !j.contains("goal")) {
    return absl::InvalidArgumentError("a tour needs \"start\" and \"goal\"");
  }
  auto start = ReadPoint(j["start"], offset);
  if (!start.ok()) return start.status();
  auto goal = ReadPoint(j["goal"], offset);
  if (!goal.ok()) return goal.status();
  t.request.start = *start;
  t.request.goal.centre = *goal;
  if (j.contains("via")) {
    if (!j["via"].is_array()) return absl::InvalidArgumentError("\"via\" must be an array");
    if (j["via"].size() > kMaxTourWaypoints) {
      return absl::InvalidArgumentError(
          absl::StrCat("at most ", kMaxTourWaypoints, " waypoints a tour"));
    }
    for (const auto& w : j["via"]) {
      auto r = ReadWaypoint(w, offset);
      if (!r.ok()) return r.status();
      t.request.waypoints.push_back(*r);
    }
  }
  return t;
}

nlohmann::ordered_json PathJson(const Polyline& path, const Vec2& offset) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const Vec2& p : path) arr.push_back({p.x() - offset.x(), p.y() - offset.y()});
  return arr;
}

struct Maps {
  std::shared_ptr<const PreparedMap> plain;
  // ClearanceMap(plain's map, --min-clearance); null without the flag.
  std::shared_ptr<const PreparedMap> grown;
  double clearance = 0;
};

// On the grown map first; else the tour on the plain map stitched passage by
// passage (PlanTourWithClearance), the passages kept under C in `fallbacks`.
TourResult PlanOne(const Maps& maps, const TourRequest& req,
                   std::vector<ClearancePassage>* fallbacks) {
  fallbacks->clear();
  if (maps.grown == nullptr) return PlanTour(*maps.plain, req);
  auto r = PlanTourWithClearance(*maps.plain, *maps.grown, req, maps.clearance);
  if (!r.ok()) {  // Only for a bad clearance, which the flag check refuses.
    TourResult failed;
    failed.outcome = PlanOutcome::kInvalidArgument;
    failed.message = std::string(r.status().message());
    return failed;
  }
  *fallbacks = std::move(r->fallbacks);
  return std::move(r->tour);
}

nlohmann::ordered_json PointJson(const Vec2& p, const Vec2& offset) {
  return {p.x() - offset.x(), p.y() - offset.y()};
}

nlohmann::ordered_json FallbacksJson(const std::vector<ClearancePassage>& fallbacks,
                                     const Vec2& offset) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const ClearancePassage& f : fallbacks) {
    nlohmann::ordered_json p;
    p["from"] = PointJson(f.from, offset);
    p["to"] = PointJson(f.to, offset);
    p["clearance"] = f.clearance;
    arr.push_back(std::move(p));
  }
  return arr;
}

nlohmann::ordered_json TourLine(const Maps& maps, const ParsedTour& tour, const Vec2& offset) {
  std::vector<ClearancePassage> fallbacks;
  const TourResult r = PlanOne(maps, tour.request, &fallbacks);
  nlohmann::ordered_json line;
  line["id"] = tour.id;
  line["status"] = std::string(PlanOutcomeName(r.outcome));
  const bool has_path = r.ok() || (r.outcome == PlanOutcome::kNoPath && !r.path.empty());
  if (has_path) {
    line["length"] = r.length;
    line["path"] = PathJson(r.path, offset);
  }
  line["reached"] = r.reached;
  if (has_path) line["min_clearance"] = MinClearance(maps.plain->map(), r.path).clearance;
  line["time_us"] = r.total_us;
  if (maps.grown != nullptr) {
    line["clearance_fallback"] = !fallbacks.empty();
    line["fallbacks"] = FallbacksJson(fallbacks, offset);
  }
  if (!r.ok()) line["message"] = r.message;
  return line;
}

// One output line per non-empty input line (at most `limit` > 0 of them).
void PlanTours(std::istream& in, const Maps& maps, PlannerKind planner, int64_t limit,
               const Vec2& offset) {
  std::string text;
  int64_t done = 0;
  for (size_t line_no = 1; std::getline(in, text); ++line_no) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (limit > 0 && done >= limit) break;
    ++done;
    auto tour = text.size() > kMaxLineBytes
                    ? absl::StatusOr<ParsedTour>(absl::InvalidArgumentError("line too long"))
                    : ParseTour(text, offset);
    if (!tour.ok()) {
      nlohmann::ordered_json line;
      line["id"] = nullptr;
      line["status"] = "INVALID_ARGUMENT";
      line["message"] = absl::StrCat("line ", line_no, ": ", tour.status().message());
      WriteJsonLine(stdout, line);
      continue;
    }
    tour->request.planner = planner;
    WriteJsonLine(stdout, TourLine(maps, *tour, offset));
  }
}

}  // namespace

int RunPlanTours(int argc, char** argv) {
  auto flags = ParsedFlags::Parse(argc, argv, 1, Specs());
  if (!flags.ok()) {
    return PrintError(kName, absl::StrCat(flags.status().message(), " (see --help)"), kExitUsage);
  }
  if (flags->help_requested()) {
    PrintUsage(stdout);
    return kExitOk;
  }
  auto map_path = flags->GetRequired("map");
  if (!map_path.ok()) return PrintError(kName, map_path.status().message(), kExitUsage);
  auto tours_path = flags->GetRequired("tours");
  if (!tours_path.ok()) return PrintError(kName, tours_path.status().message(), kExitUsage);
  auto planner = ParsePlannerKind(flags->Get("planner").value_or("dp_plus"));
  if (!planner.ok()) return PrintError(kName, planner.status().message(), kExitUsage);
  auto radius = flags->GetDouble("robot-radius", 0);
  if (!radius.ok()) return PrintError(kName, radius.status().message(), kExitUsage);
  if (*radius < 0) return PrintError(kName, "--robot-radius must be >= 0", kExitUsage);
  auto clearance = flags->GetDouble("min-clearance", 0);
  if (!clearance.ok()) return PrintError(kName, clearance.status().message(), kExitUsage);
  if (*clearance < 0) return PrintError(kName, "--min-clearance must be >= 0", kExitUsage);
  auto limit = flags->GetInt("limit", -1);
  if (!limit.ok()) return PrintError(kName, limit.status().message(), kExitUsage);
  if (flags->Has("limit") && *limit < 1)
    return PrintError(kName, "--limit must be >= 1", kExitUsage);

  std::ifstream in(*tours_path);
  if (!in) return PrintError(kName, absl::StrCat("cannot open '", *tours_path, "'"), kExitError);
  MapReadOptions read_opts;
  read_opts.unknown_is_free = flags->Has("unknown-is-free");
  auto format = MapFormatFromPath(*map_path);
  if (!format.ok()) return PrintError(kName, format.status(), kExitError);
  PrepareOptions prep;
  prep.robot_radius = *radius;
  auto loaded = LoadPreparedMap(*map_path, read_opts, prep);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);
  Maps maps;
  maps.plain = loaded->prepared;
  if (*clearance > 0) {
    auto grown_map = ClearanceMap(maps.plain->map(), *clearance);
    if (!grown_map.ok()) return PrintError(kName, grown_map.status(), kExitError);
    auto grown = PreparedMap::Create(*grown_map, {});
    if (!grown.ok()) return PrintError(kName, grown.status(), kExitError);
    maps.grown = *grown;
    maps.clearance = *clearance;
    (void)maps.grown->refinement_visibility();
  }
  // The corner graph is built here (the server builds it at registration),
  // so time_us is the tour alone.
  (void)maps.plain->refinement_visibility();
  const PrepareStats st = maps.plain->stats();
  nlohmann::ordered_json info;
  info["map"] = MapName(loaded->map);
  info["prepare_ms"] = st.prepare_ms;
  info["corner_graph_ms"] = st.corner_graph_ms;
  WriteJsonLine(stderr, info);
  std::fflush(stderr);

  const Vec2 offset = *format == MapFormat::kMovingAi ? Vec2(0.5, 0.5) : Vec2(0, 0);
  PlanTours(in, maps, *planner, *limit, offset);
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
