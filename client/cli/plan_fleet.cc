// dpnav plan-fleet: conflict-free timed paths for the first N robots of a
// scenario file (core/fleet/fleet.h), the benchmark protocol of the
// continuous-time multi-agent path finding literature.
//   stdout: one JSON line per robot
//     {"id":k,"status":"OK","path":[[x,y,t],...],"arrival":T}
//   then one summary line
//     {"agents":N,"solved":n,"sum_of_costs":S,"makespan":M,"time_ms":T,"lower_bound":L}
//   where L is the sum of the robots' single-robot optimal travel times (the
//   exact visibility planner on the map grown by the radius);
//   stderr: one JSON line with the planner's other figures (and errors).
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/map_loading.h"
#include "core/fleet/fleet.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "core/render/fleet_svg.h"

namespace dpnav::cli {
namespace {

constexpr absl::string_view kName = "plan-fleet";
constexpr double kMaxTimeLimitSeconds = 24 * 3600;

const std::vector<FlagSpec>& Specs() {
  static const auto* specs = new std::vector<FlagSpec>{
      {"map", "FILE", "the map: .json (rectangle world), .map (MovingAI), .yaml (ROS)"},
      {"scen", "FILE", "the robots: a MovingAI .scen file (one robot per line)"},
      {"agents", "N", "the number of robots: the first N lines of the scenario"},
      {"radius", "R", "robot radius in world units (default sqrt(2)/4)"},
      {"speed", "V", "robot speed in world units per second (default 1)"},
      {"time-limit", "SECONDS", "planning time limit (default 30)"},
      {"seed", "S", "seed of the random priority orders (default 1)"},
      {"unknown-is-free", "", "ROS maps: unknown cells count as free (default: blocked)"},
      {"svg", "FILE", "also write an animated SVG of the robots' timed paths"},
  };
  return *specs;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav plan-fleet --map FILE --scen FILE --agents N [--radius R] "
               "[--speed V] [--time-limit SECONDS] [--seed S] [--unknown-is-free] [--svg FILE]\n%s"
               "stdout: one JSON line per robot, then a summary line; stderr: one JSON line "
               "of figures.\nexit: 0 when it ran (even if robots failed), 1 bad input, "
               "2 bad flags.\n",
               FlagHelp(Specs()).c_str());
}

nlohmann::ordered_json TimedPathJson(const TimedPath& path) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const TimedPoint& p : path) arr.push_back({p.p.x(), p.p.y(), p.t});
  return arr;
}

// The flags once checked.
struct FleetFlags {
  std::string map_path;
  std::string scen_path;
  int64_t agents = 0;
  double radius = 0;
  double speed = 0;
  double time_limit_seconds = 0;
  int64_t seed = 0;
  bool unknown_is_free = false;
  std::string svg_path;  // Empty: no picture.
};

// kExitOk and *out filled, or the exit code of the error it printed.
int CheckFlags(const ParsedFlags& flags, FleetFlags* out) {
  auto map_path = flags.GetRequired("map");
  if (!map_path.ok()) return PrintError(kName, map_path.status().message(), kExitUsage);
  auto scen_path = flags.GetRequired("scen");
  if (!scen_path.ok()) return PrintError(kName, scen_path.status().message(), kExitUsage);
  if (!flags.Has("agents")) return PrintError(kName, "--agents is required", kExitUsage);
  auto agents = flags.GetInt("agents", 0);
  if (!agents.ok()) return PrintError(kName, agents.status().message(), kExitUsage);
  if (*agents < 1 || *agents > static_cast<int64_t>(kMaxFleetRobots)) {
    return PrintError(kName, absl::StrCat("--agents must be in 1..", kMaxFleetRobots), kExitUsage);
  }
  auto radius = flags.GetDouble("radius", std::sqrt(2.0) / 4);
  if (!radius.ok()) return PrintError(kName, radius.status().message(), kExitUsage);
  if (!(*radius >= 0)) return PrintError(kName, "--radius must be >= 0", kExitUsage);
  auto speed = flags.GetDouble("speed", 1);
  if (!speed.ok()) return PrintError(kName, speed.status().message(), kExitUsage);
  if (!(*speed > 0) || !std::isfinite(*speed)) {
    return PrintError(kName, "--speed must be > 0", kExitUsage);
  }
  auto limit = flags.GetDouble("time-limit", 30);
  if (!limit.ok()) return PrintError(kName, limit.status().message(), kExitUsage);
  if (!(*limit > 0) || *limit > kMaxTimeLimitSeconds) {
    return PrintError(
        kName, absl::StrCat("--time-limit must be in (0, ", kMaxTimeLimitSeconds, "]"), kExitUsage);
  }
  auto seed = flags.GetInt("seed", 1);
  if (!seed.ok()) return PrintError(kName, seed.status().message(), kExitUsage);
  *out = {*std::move(map_path),
          *std::move(scen_path),
          *agents,
          *radius,
          *speed,
          *limit,
          *seed,
          flags.Has("unknown-is-free"),
          flags.Get("svg").value_or("")};
  return kExitOk;
}

// The robots of the first lines of the scenario, with the map they move in.
struct FleetInput {
  LoadedMap loaded;
  std::vector<FleetRobot> robots;
};

// kExitOk and *out filled, or the exit code of the error it printed.
int LoadInput(const FleetFlags& f, FleetInput* out) {
  MapReadOptions read_opts;
  read_opts.unknown_is_free = f.unknown_is_free;
  auto format = MapFormatFromPath(f.map_path);
  if (!format.ok()) return PrintError(kName, format.status(), kExitError);
  auto queries = ReadScenarioFile(f.scen_path);
  if (!queries.ok()) return PrintError(kName, queries.status(), kExitError);
  if (queries->size() < static_cast<size_t>(f.agents)) {
    return PrintError(kName,
                      absl::StrCat("the scenario has ", queries->size(),
                                   " lines, fewer than --agents ", f.agents),
                      kExitError);
  }
  PrepareOptions prep_opts;
  prep_opts.robot_radius = f.radius;
  auto loaded = LoadPreparedMap(f.map_path, read_opts, prep_opts);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);
  out->loaded = *std::move(loaded);
  out->robots.clear();
  for (int64_t k = 0; k < f.agents; ++k) {
    const auto [start, goal] = QueryPoints(*format, (*queries)[k]);
    out->robots.push_back({k, start, goal, f.radius, f.speed});
  }
  return kExitOk;
}

// The sum of the robots' single-robot travel times: no fleet plan beats it.
struct LowerBound {
  double seconds = 0;
  int robots_planned = 0;  // Those the planner found a path for.
  double ms = 0;
};

// Each robot alone, by the exact visibility planner.
LowerBound AloneLowerBound(const PreparedMap& prepared, const std::vector<FleetRobot>& robots) {
  LowerBound lb;
  const absl::Time t0 = absl::Now();
  for (const FleetRobot& r : robots) {
    PlanRequest req;
    req.start = r.start;
    req.goal = r.goal;
    req.planner = PlannerKind::kVisibility;
    const PlanResult res = Plan(prepared, req);
    if (res.ok()) {
      lb.seconds += res.length / r.speed;
      ++lb.robots_planned;
    }
  }
  lb.ms = absl::ToDoubleMilliseconds(absl::Now() - t0);
  return lb;
}

void PrintRobotLines(const std::vector<FleetRobot>& robots, const FleetResult& result) {
  for (size_t k = 0; k < robots.size(); ++k) {
    const RobotPlan& p = result.robots[k];
    nlohmann::ordered_json line;
    line["id"] = robots[k].id;
    line["status"] = std::string(RobotOutcomeName(p.outcome));
    if (p.outcome == RobotOutcome::kOk) {
      line["path"] = TimedPathJson(p.path);
      line["arrival"] = p.arrival;
    } else if (!p.message.empty()) {
      line["message"] = p.message;
    }
    WriteJsonLine(stdout, line);
  }
}

void PrintSummaryLine(size_t agents, const FleetResult& result, const LowerBound& lb) {
  nlohmann::ordered_json summary;
  summary["agents"] = agents;
  summary["solved"] = result.solved_robots;
  summary["sum_of_costs"] = result.sum_of_costs;
  summary["makespan"] = result.makespan;
  summary["time_ms"] = result.total_ms;
  summary["lower_bound"] = lb.seconds;
  WriteJsonLine(stdout, summary);
}

void PrintFiguresLine(const Map& map, const FleetResult& result, const LowerBound& lb) {
  nlohmann::ordered_json info;
  info["map"] = MapName(map);
  info["all_solved"] = result.solved;
  info["first_solution_ms"] = result.first_solution_ms;
  info["roadmap_ms"] = result.roadmap_ms;
  info["orders_tried"] = result.orders_tried;
  info["improvements"] = result.improvements;
  info["lower_bound_robots"] = lb.robots_planned;
  info["lower_bound_ms"] = lb.ms;
  if (!result.message.empty()) info["message"] = result.message;
  WriteJsonLine(stderr, info);
}

// The animated picture of the robots that have paths (core/render/fleet_svg.h).
absl::Status WriteFleetSvg(const FleetFlags& f, const Map& map, const FleetResult& result) {
  std::vector<FleetSvgRobot> robots;
  for (const RobotPlan& p : result.robots) {
    if (p.outcome != RobotOutcome::kOk) continue;
    FleetSvgRobot r;
    r.label = absl::StrCat("robot ", p.id);
    for (const TimedPoint& q : p.path) {
      r.points.push_back(q.p);
      r.times.push_back(q.t);
    }
    r.radius = f.radius;
    robots.push_back(std::move(r));
  }
  FleetSvgOptions options;
  auto format = MapFormatFromPath(f.map_path);
  options.y_axis = format.ok() && *format == MapFormat::kMovingAi ? YAxis::kDown : YAxis::kUp;
  absl::StatusOr<std::string> svg = RenderFleetSvg(map, robots, options);
  if (!svg.ok()) return svg.status();
  return WriteFileBytes(f.svg_path, *svg);
}

}  // namespace

int RunPlanFleet(int argc, char** argv) {
  auto flags = ParsedFlags::Parse(argc, argv, 1, Specs());
  if (!flags.ok()) {
    return PrintError(kName, absl::StrCat(flags.status().message(), " (see --help)"), kExitUsage);
  }
  if (flags->help_requested()) {
    PrintUsage(stdout);
    return kExitOk;
  }
  FleetFlags f;
  if (int code = CheckFlags(*flags, &f); code != kExitOk) return code;
  FleetInput input;
  if (int code = LoadInput(f, &input); code != kExitOk) return code;
  const LowerBound lb = AloneLowerBound(*input.loaded.prepared, input.robots);

  FleetOptions options;
  options.seed = static_cast<uint64_t>(f.seed);
  const StopCondition stop(absl::Now() + absl::Seconds(f.time_limit_seconds), {});
  const FleetResult result = PlanFleet(input.loaded.map, input.robots, options, stop);

  PrintRobotLines(input.robots, result);
  PrintSummaryLine(input.robots.size(), result, lb);
  PrintFiguresLine(input.loaded.map, result, lb);
  if (!f.svg_path.empty()) {
    if (absl::Status s = WriteFleetSvg(f, input.loaded.map, result); !s.ok()) {
      return PrintError(kName, s, kExitError);
    }
  }
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
