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
  };
  return *specs;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav plan-fleet --map FILE --scen FILE --agents N [--radius R] "
               "[--speed V] [--time-limit SECONDS] [--seed S] [--unknown-is-free]\n%s"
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
  auto map_path = flags->GetRequired("map");
  if (!map_path.ok()) return PrintError(kName, map_path.status().message(), kExitUsage);
  auto scen_path = flags->GetRequired("scen");
  if (!scen_path.ok()) return PrintError(kName, scen_path.status().message(), kExitUsage);
  if (!flags->Has("agents")) return PrintError(kName, "--agents is required", kExitUsage);
  auto agents = flags->GetInt("agents", 0);
  if (!agents.ok()) return PrintError(kName, agents.status().message(), kExitUsage);
  if (*agents < 1 || *agents > static_cast<int64_t>(kMaxFleetRobots)) {
    return PrintError(kName, absl::StrCat("--agents must be in 1..", kMaxFleetRobots), kExitUsage);
  }
  auto radius = flags->GetDouble("radius", std::sqrt(2.0) / 4);
  if (!radius.ok()) return PrintError(kName, radius.status().message(), kExitUsage);
  if (!(*radius >= 0)) return PrintError(kName, "--radius must be >= 0", kExitUsage);
  auto speed = flags->GetDouble("speed", 1);
  if (!speed.ok()) return PrintError(kName, speed.status().message(), kExitUsage);
  if (!(*speed > 0) || !std::isfinite(*speed)) {
    return PrintError(kName, "--speed must be > 0", kExitUsage);
  }
  auto limit = flags->GetDouble("time-limit", 30);
  if (!limit.ok()) return PrintError(kName, limit.status().message(), kExitUsage);
  if (!(*limit > 0) || *limit > kMaxTimeLimitSeconds) {
    return PrintError(
        kName, absl::StrCat("--time-limit must be in (0, ", kMaxTimeLimitSeconds, "]"), kExitUsage);
  }
  auto seed = flags->GetInt("seed", 1);
  if (!seed.ok()) return PrintError(kName, seed.status().message(), kExitUsage);

  MapReadOptions read_opts;
  read_opts.unknown_is_free = flags->Has("unknown-is-free");
  auto format = MapFormatFromPath(*map_path);
  if (!format.ok()) return PrintError(kName, format.status(), kExitError);
  auto queries = ReadScenarioFile(*scen_path);
  if (!queries.ok()) return PrintError(kName, queries.status(), kExitError);
  if (queries->size() < static_cast<size_t>(*agents)) {
    return PrintError(
        kName,
        absl::StrCat("the scenario has ", queries->size(), " lines, fewer than --agents ", *agents),
        kExitError);
  }
  PrepareOptions prep_opts;
  prep_opts.robot_radius = *radius;
  auto loaded = LoadPreparedMap(*map_path, read_opts, prep_opts);
  if (!loaded.ok()) return PrintError(kName, loaded.status(), kExitError);

  std::vector<FleetRobot> robots;
  for (int64_t k = 0; k < *agents; ++k) {
    const auto [start, goal] = QueryPoints(*format, (*queries)[k]);
    robots.push_back({k, start, goal, *radius, *speed});
  }
  // The lower bound: each robot alone, by the exact visibility planner.
  double lower_bound = 0;
  int alone_ok = 0;
  const absl::Time lb_t0 = absl::Now();
  for (const FleetRobot& r : robots) {
    PlanRequest req;
    req.start = r.start;
    req.goal = r.goal;
    req.planner = PlannerKind::kVisibility;
    const PlanResult res = Plan(*loaded->prepared, req);
    if (res.ok()) {
      lower_bound += res.length / r.speed;
      ++alone_ok;
    }
  }
  const double lower_bound_ms = absl::ToDoubleMilliseconds(absl::Now() - lb_t0);

  FleetOptions options;
  options.seed = static_cast<uint64_t>(*seed);
  const StopCondition stop(absl::Now() + absl::Seconds(*limit), {});
  const FleetResult result = PlanFleet(loaded->map, robots, options, stop);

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
  nlohmann::ordered_json summary;
  summary["agents"] = robots.size();
  summary["solved"] = result.solved_robots;
  summary["sum_of_costs"] = result.sum_of_costs;
  summary["makespan"] = result.makespan;
  summary["time_ms"] = result.total_ms;
  summary["lower_bound"] = lower_bound;
  WriteJsonLine(stdout, summary);
  nlohmann::ordered_json info;
  info["map"] = MapName(loaded->map);
  info["all_solved"] = result.solved;
  info["first_solution_ms"] = result.first_solution_ms;
  info["roadmap_ms"] = result.roadmap_ms;
  info["orders_tried"] = result.orders_tried;
  info["improvements"] = result.improvements;
  info["lower_bound_robots"] = alone_ok;
  info["lower_bound_ms"] = lower_bound_ms;
  if (!result.message.empty()) info["message"] = result.message;
  WriteJsonLine(stderr, info);
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kName, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
