#include "client/cli_server/plan_fleet_remote.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "core/io/scenario.h"

namespace dpnav::cli {
namespace {

constexpr absl::string_view kLabel = "--server plan-fleet";  // PrintError adds "dpnav ".
// The server refuses more (server/fleet_service.h); checked there.
constexpr int64_t kMaxAgents = 100000;

// "OK", "NO_PATH", ... (the names `dpnav plan-fleet` prints).
std::string FleetOutcomeText(v1::FleetOutcome outcome) {
  std::string name = v1::FleetOutcome_Name(outcome);
  constexpr absl::string_view kPrefix = "FLEET_OUTCOME_";
  if (absl::string_view(name).substr(0, kPrefix.size()) == kPrefix) name.erase(0, kPrefix.size());
  return name.empty() ? "UNKNOWN" : name;
}

// The robots from the scenario and the numbers from the flags.
absl::Status BuildRequest(const ParsedFlags& flags, v1::PlanFleetRequest* request, int* exit_code) {
  *exit_code = kExitUsage;
  if (flags.Has("map-id") && flags.Has("map")) {
    return absl::InvalidArgumentError("give --map-id or --map, not both");
  }
  auto map = flags.GetRequired(flags.Has("map") ? "map" : "map-id");
  if (!map.ok()) return map.status();
  request->set_map_id(*map);
  auto scen = flags.GetRequired("scen");
  if (!scen.ok()) return scen.status();
  if (!flags.Has("agents")) return absl::InvalidArgumentError("--agents is required");
  auto agents = flags.GetInt("agents", 0);
  if (!agents.ok()) return agents.status();
  if (*agents < 1 || *agents > kMaxAgents) {
    return absl::InvalidArgumentError(absl::StrCat("--agents must be in 1..", kMaxAgents));
  }
  auto radius = flags.GetDouble("radius", std::sqrt(2.0) / 4);
  if (!radius.ok()) return radius.status();
  auto speed = flags.GetDouble("speed", 1);
  if (!speed.ok()) return speed.status();
  auto limit = flags.GetDouble("time-limit", 30);
  if (!limit.ok()) return limit.status();
  auto seed = flags.GetInt("seed", 1);
  if (!seed.ok()) return seed.status();
  if (*seed < 0) return absl::InvalidArgumentError("--seed must be >= 0");
  request->set_time_limit_s(*limit);
  request->set_seed(static_cast<uint64_t>(*seed));
  request->set_lower_bound(!flags.Has("no-lower-bound"));

  *exit_code = kExitError;
  auto queries = ReadScenarioFile(*scen);
  if (!queries.ok()) return queries.status();
  if (queries->size() < static_cast<size_t>(*agents)) {
    return absl::InvalidArgumentError(absl::StrCat("the scenario has ", queries->size(),
                                                   " lines, fewer than --agents ", *agents));
  }
  const MapFormat format =
      flags.Has("world-coordinates") ? MapFormat::kRectWorldJson : MapFormat::kMovingAi;
  for (int64_t k = 0; k < *agents; ++k) {
    const auto [start, goal] = QueryPoints(format, (*queries)[k]);
    v1::FleetRobot* r = request->add_robots();
    r->set_id(k);
    r->mutable_start()->set_x(start.x());
    r->mutable_start()->set_y(start.y());
    r->mutable_goal()->set_x(goal.x());
    r->mutable_goal()->set_y(goal.y());
    r->set_radius(*radius);
    r->set_speed(*speed);
  }
  *exit_code = kExitOk;
  return absl::OkStatus();
}

void PrintLines(const v1::PlanFleetResponse& response) {
  for (const v1::FleetRobotPlan& p : response.robots()) {
    nlohmann::ordered_json line;
    line["id"] = p.id();
    line["status"] = FleetOutcomeText(p.outcome());
    if (p.outcome() == v1::FLEET_OUTCOME_OK) {
      nlohmann::ordered_json path = nlohmann::ordered_json::array();
      for (const v1::TimedPoint& q : p.path()) path.push_back({q.x(), q.y(), q.t()});
      line["path"] = std::move(path);
      line["arrival"] = p.arrival_s();
    } else if (!p.message().empty()) {
      line["message"] = p.message();
    }
    WriteJsonLine(stdout, line);
  }
  nlohmann::ordered_json summary;
  summary["agents"] = response.robots_size();
  summary["solved"] = response.solved_robots();
  summary["sum_of_costs"] = response.sum_of_costs_s();
  summary["makespan"] = response.makespan_s();
  summary["time_ms"] = static_cast<double>(response.plan_us()) / 1e3;
  summary["lower_bound"] = response.lower_bound_s();
  WriteJsonLine(stdout, summary);
  nlohmann::ordered_json info;
  info["all_solved"] = response.solved();
  info["first_solution_ms"] = response.first_solution_ms();
  info["roadmap_ms"] = response.roadmap_ms();
  info["orders_tried"] = response.orders_tried();
  info["queue_us"] = response.queue_us();
  if (!response.message().empty()) info["message"] = response.message();
  WriteJsonLine(stderr, info);
}

}  // namespace

std::vector<FlagSpec> RemotePlanFleetFlagSpecs() {
  return {
      {"map-id", "ID", "the map id (from `register`); --map ID works too"},
      {"map", "ID", "same as --map-id"},
      {"scen", "FILE", "the robots: a MovingAI .scen file (one robot per line)"},
      {"agents", "N", "the number of robots: the first N lines of the scenario"},
      {"radius", "R", "robot radius in world units (default sqrt(2)/4)"},
      {"speed", "V", "robot speed in world units per second (default 1)"},
      {"time-limit", "SECONDS", "planning time limit (default 30; the server caps it)"},
      {"seed", "S", "seed of the random priority orders (default 1)"},
      {"world-coordinates", "", "the scenario's points are world coordinates, not cells"},
      {"no-lower-bound", "", "do not ask for the lower bound (printed as -1)"},
  };
}

int RunRemotePlanFleet(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  v1::PlanFleetRequest request;
  int exit_code = kExitOk;
  if (absl::Status s = BuildRequest(flags, &request, &exit_code); !s.ok()) {
    return PrintError(kLabel, s.message(), exit_code);
  }
  auto response = client.PlanFleet(request);
  if (!response.ok()) return PrintError(kLabel, response.status(), kExitError);
  PrintLines(*response);
  std::fflush(stdout);
  if (std::ferror(stdout)) return PrintError(kLabel, "error writing stdout", kExitError);
  return kExitOk;
}

}  // namespace dpnav::cli
