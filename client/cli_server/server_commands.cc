// The dpnav CLI's server commands (declared in client/cli/commands.h):
//
//   dpnav --server ADDR [connection flags] register FILE [--robot-radius R] ...
//   dpnav --server ADDR maps [--json]
//   dpnav --server ADDR get ID
//   dpnav --server ADDR delete ID
//   dpnav --server ADDR plan --map ID --from X,Y --to X,Y [--planner P] [--json]
//   dpnav --server ADDR health [--service NAME]
//   dpnav --server ADDR render --map-id ID --from X,Y --to X,Y --out F.svg|F.png ...
//   dpnav --server ADDR update|watch|validate ... (live maps: live_map_commands.h)
//   dpnav --server ADDR plan-fleet --map-id ID --scen FILE --agents N ... (plan_fleet_remote.h)
//
// Connection flags (--tls-ca, --tls-cert, --tls-key, --tls-server-name,
// --token, --deadline-ms) go before or after the command. Results go to
// stdout; an error is one line on stderr and a non-zero exit (1: the call
// failed or the plan found no path, 2: bad flags).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli_server/connection_flags.h"
#include "client/cli_server/live_map_commands.h"
#include "client/cli_server/plan_fleet_remote.h"
#include "client/cli_server/plan_order_flags.h"
#include "client/cli_server/render_remote.h"
#include "dpnav/client.h"

namespace dpnav::cli {
namespace {

struct ServerCommand {
  const char* name;
  const char* args;  // Usage after the name.
  int positionals;   // Required positional arguments.
  std::vector<FlagSpec> flags;
  int (*run)(Client& client, const ParsedFlags& flags, const std::vector<std::string>& args);
};

std::string Label(const char* command) { return absl::StrCat("dpnav ", command); }

int RunRegister(Client& client, const ParsedFlags& flags, const std::vector<std::string>& args) {
  const std::string label = Label("register");
  v1::PrepareOptions options;
  auto radius = flags.GetDouble("robot-radius", 0);
  if (!radius.ok()) return PrintError(label, radius.status().message(), kExitUsage);
  if (*radius < 0) return PrintError(label, "--robot-radius must be >= 0", kExitUsage);
  auto resolution = flags.GetDouble("raster-resolution", 0);
  if (!resolution.ok()) return PrintError(label, resolution.status().message(), kExitUsage);
  if (*resolution < 0) return PrintError(label, "--raster-resolution must be >= 0", kExitUsage);
  options.set_robot_radius(*radius);
  options.set_raster_resolution(*resolution);
  options.set_unknown_is_free(flags.Has("unknown-is-free"));
  auto response = client.RegisterMapFile(args[0], options);
  if (!response.ok()) return PrintError(label, response.status(), kExitError);
  std::printf("%s\n", response->map_id().c_str());
  return kExitOk;
}

nlohmann::ordered_json MapInfoJson(const v1::MapInfo& m) {
  nlohmann::ordered_json j;
  j["map_id"] = m.map_id();
  j["name"] = m.name();
  j["kind"] = m.kind();
  j["map_kind"] = v1::MapKind_Name(m.map_kind());
  j["bounds"] = {m.min_x(), m.min_y(), m.max_x(), m.max_y()};
  j["robot_radius"] = m.options().robot_radius();
  j["raster"] = {m.raster_width(), m.raster_height()};
  j["skeleton_vertices"] = m.skeleton_vertices();
  j["skeleton_arcs"] = m.skeleton_arcs();
  j["prepare_ms"] = m.prepare_ms();
  j["bytes_held"] = m.bytes_held();
  j["cached"] = m.cached();
  return j;
}

int RunMaps(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  auto response = client.ListMaps();
  if (!response.ok()) return PrintError(Label("maps"), response.status(), kExitError);
  const bool json = flags.Has("json");
  for (const v1::MapInfo& m : response->maps()) {
    if (json) {
      WriteJsonLine(stdout, MapInfoJson(m));
    } else {
      std::printf("%s  %s  %s  [%g, %g]-[%g, %g]  raster %ux%u  skeleton %llu/%llu%s\n",
                  m.map_id().c_str(), m.name().c_str(), m.kind().c_str(), m.min_x(), m.min_y(),
                  m.max_x(), m.max_y(), m.raster_width(), m.raster_height(),
                  static_cast<unsigned long long>(m.skeleton_vertices()),
                  static_cast<unsigned long long>(m.skeleton_arcs()), m.cached() ? "  cached" : "");
    }
  }
  return kExitOk;
}

int RunGet(Client& client, const ParsedFlags&, const std::vector<std::string>& args) {
  auto response = client.GetMap(args[0]);
  if (!response.ok()) return PrintError(Label("get"), response.status(), kExitError);
  WriteJsonLine(stdout, MapInfoJson(response->info()));
  return kExitOk;
}

int RunDelete(Client& client, const ParsedFlags&, const std::vector<std::string>& args) {
  auto response = client.DeleteMap(args[0]);
  if (!response.ok()) return PrintError(Label("delete"), response.status(), kExitError);
  return kExitOk;
}

int RunPlan(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  const std::string label = Label("plan");
  v1::PlanPathRequest request;
  auto map = flags.GetRequired("map");
  if (!map.ok()) return PrintError(label, map.status().message(), kExitUsage);
  request.set_map_id(*map);
  for (const char* name : {"from", "to"}) {
    auto text = flags.GetRequired(name);
    if (!text.ok()) return PrintError(label, text.status().message(), kExitUsage);
    auto p = ParsePointFlag(name, *text);
    if (!p.ok()) return PrintError(label, p.status().message(), kExitUsage);
    *(name[0] == 'f' ? request.mutable_start() : request.mutable_goal()) = *p;
  }
  v1::PlanOptions* options = request.mutable_options();
  if (auto planner = flags.Get("planner")) {
    auto p = PlannerFromName(*planner);
    if (!p.ok()) return PrintError(label, p.status().message(), kExitUsage);
    options->set_planner(*p);
  }
  auto window = flags.GetInt("window", 0);
  if (!window.ok()) return PrintError(label, window.status().message(), kExitUsage);
  if (*window < 0 || *window > 1000001)
    return PrintError(label, "--window out of range", kExitUsage);
  options->set_window(static_cast<uint32_t>(*window));
  auto cell = flags.GetDouble("cell", 0);
  if (!cell.ok()) return PrintError(label, cell.status().message(), kExitUsage);
  if (*cell < 0) return PrintError(label, "--cell must be >= 0", kExitUsage);
  options->set_cell_size(*cell);
  auto tolerance = flags.GetDouble("goal-tolerance", 0);
  if (!tolerance.ok()) return PrintError(label, tolerance.status().message(), kExitUsage);
  if (*tolerance < 0) return PrintError(label, "--goal-tolerance must be >= 0", kExitUsage);
  options->set_goal_tolerance(*tolerance);
  if (flags.Has("robot-radius")) {
    auto radius = flags.GetDouble("robot-radius", 0);
    if (!radius.ok()) return PrintError(label, radius.status().message(), kExitUsage);
    if (*radius < 0) return PrintError(label, "--robot-radius must be >= 0", kExitUsage);
    options->set_robot_radius(*radius);
  }

  if (absl::Status s = AddOrderFlags(flags, &request); !s.ok()) {
    return PrintError(label, s.message(), kExitUsage);
  }

  auto response = client.PlanPath(request);
  if (!response.ok()) return PrintError(label, response.status(), kExitError);
  const bool ok = response->outcome() == v1::OUTCOME_OK;
  const std::string status = OutcomeName(response->outcome());
  if (flags.Has("json")) {
    // The `dpnav plan-batch` line format.
    nlohmann::ordered_json line;
    line["id"] = 0;
    line["status"] = status;
    if (ok) {
      line["length"] = response->length();
      nlohmann::ordered_json path = nlohmann::ordered_json::array();
      for (const v1::Point& p : response->path()) path.push_back({p.x(), p.y()});
      line["path"] = std::move(path);
      line["time_us"] = response->plan_us();
      line["initial_length"] = response->initial_length();
      if (IsOrder(request)) AddOrderJson(*response, &line);
    } else {
      line["message"] = response->message();
      line["time_us"] = response->plan_us();
    }
    WriteJsonLine(stdout, line);
    return ok ? kExitOk : kExitError;
  }
  if (!ok) return PrintError(label, absl::StrCat(status, ": ", response->message()), kExitError);
  std::printf("# OK length %.6g (initial %.6g), %d points, plan %lld us, queue %lld us%s\n",
              response->length(), response->initial_length(), response->path_size(),
              static_cast<long long>(response->plan_us()),
              static_cast<long long>(response->queue_us()),
              response->goal_adjusted() ? ", goal adjusted" : "");
  for (const v1::Point& p : response->path()) std::printf("%.17g %.17g\n", p.x(), p.y());
  if (IsOrder(request)) PrintOrderSummary(*response);
  return kExitOk;
}

int RunHealth(Client& client, const ParsedFlags& flags, const std::vector<std::string>&) {
  auto status = client.CheckHealth(flags.Get("service").value_or(""));
  if (!status.ok()) return PrintError(Label("health"), status.status(), kExitError);
  std::printf("%s\n", HealthStatusName(*status));
  return *status == HealthStatus::kServing ? kExitOk : kExitError;
}

const std::vector<ServerCommand>& Commands() {
  static const auto* const kCommands = new std::vector<ServerCommand>{
      {"register",
       "FILE [--robot-radius R] [--raster-resolution R] [--unknown-is-free]",
       1,
       {{"robot-radius", "R", "grow obstacles by the robot's radius (world units)"},
        {"raster-resolution", "R", "raster cell size for rectangle worlds (0: default)"},
        {"unknown-is-free", "", "ROS maps: unknown cells are free"}},
       RunRegister},
      {"maps", "[--json]", 0, {{"json", "", "one JSON object per map"}}, RunMaps},
      {"get", "ID", 1, {}, RunGet},
      {"delete", "ID", 1, {}, RunDelete},
      {"plan",
       "--map ID --from X,Y --to X,Y [--planner P] [--json]",
       0,
       {{"map", "ID", "the map id (from `register`)"},
        {"from", "X,Y", "start"},
        {"to", "X,Y", "goal"},
        {"planner", "P", "dp_plus (default), dp, skeleton or visibility"},
        {"window", "W", "DP window (odd; 0: default)"},
        {"cell", "C", "DP cell size (0: default)"},
        {"goal-tolerance", "T", "accept a free goal this close to --to"},
        {"robot-radius", "R", "plan for this robot radius instead of the map's"},
        {"json", "", "one JSON object in the `plan-batch` line format"},
        {"via", "X,Y[,R]", "a waypoint (R: allowed deviation; X,Y,RX,RY an ellipse); repeatable",
         true},
        {"goal-heading", "DEG", "the heading at the goal, degrees"},
        {"speed", "V", "with speed: arrival times and the ETA"},
        {"acceleration", "A", "acceleration limit for the times (0: none)"},
        {"turning-radius", "R", "replace corners by arcs of radius R that stay free"},
        {"start-heading", "DEG", "the heading at the start, degrees (with --turning-radius)"},
        {"min-clearance", "C",
         "keep C off obstacles where the map allows; narrower passages listed"},
        {"clearance-weight", "W",
         "the clearance/length dial in [0, 1]: keep W times the skeleton route's greatest "
         "clearance where it fits; not with --min-clearance"}},
       RunPlan},
      {"health", "[--service NAME]", 0, {{"service", "NAME", "(default: the server)"}}, RunHealth},
      {"render", kRemoteRenderArgs, 0, RemoteRenderFlagSpecs(), RunRemoteRender},
      {"update", kUpdateArgs, 0, UpdateFlagSpecs(), RunUpdate},
      {"watch", kWatchArgs, 0, WatchFlagSpecs(), RunWatch},
      {"validate", kValidateArgs, 0, ValidateFlagSpecs(), RunValidate},
      {"plan-fleet", kRemotePlanFleetArgs, 0, RemotePlanFleetFlagSpecs(), RunRemotePlanFleet},
  };
  return *kCommands;
}

void PrintServerUsage(std::FILE* out) {
  std::fprintf(out, "usage: dpnav --server ADDR [connection flags] <command> ...\n\ncommands:\n");
  for (const ServerCommand& c : Commands()) std::fprintf(out, "  %s %s\n", c.name, c.args);
  std::fprintf(out,
               "\nADDR: host:port, dns:///name:port or ipv4:a:p,b:q (round robin)\n"
               "connection flags (before or after the command):\n%s"
               "exit: 0 ok, 1 the call failed (or no path / not SERVING), 2 bad flags\n",
               FlagHelp(ConnectionFlagSpecs()).c_str());
}

bool TakesValue(const std::vector<FlagSpec>& specs, absl::string_view arg) {
  if (!absl::ConsumePrefix(&arg, "--") || arg.find('=') != absl::string_view::npos) return false;
  for (const FlagSpec& s : specs) {
    if (s.name == arg) return s.takes_value();
  }
  return false;
}

const ServerCommand* FindCommand(absl::string_view name) {
  const ServerCommand* command = nullptr;
  for (const ServerCommand& c : Commands()) {
    if (name == c.name) command = &c;
  }
  return command;
}

// The command's arguments split into flags (with their values) and
// positional arguments.
void SplitCommandArgs(int argc, char** argv, const std::vector<FlagSpec>& specs,
                      std::vector<std::string>* flag_args, std::vector<std::string>* positionals) {
  for (int k = 0; k < argc; ++k) {
    const absl::string_view arg = argv[k];
    if (arg.substr(0, 2) == "--" || arg == "-h") {
      flag_args->emplace_back(arg);
      if (TakesValue(specs, arg) && k + 1 < argc) flag_args->emplace_back(argv[++k]);
    } else {
      positionals->emplace_back(arg);
    }
  }
}

}  // namespace

int RunServerCommand(int argc, char** argv) {
  const std::string label = "dpnav --server";
  // argv[0] is "--server" or "--server=ADDR".
  std::string target;
  int k = 1;
  if (absl::string_view first = argv[0]; absl::ConsumePrefix(&first, "--server=")) {
    target = std::string(first);
  } else {
    if (argc < 2) return PrintError(label, "--server needs an address", kExitUsage);
    target = argv[1];
    k = 2;
  }
  if (target.empty()) return PrintError(label, "--server needs an address", kExitUsage);
  const std::vector<FlagSpec> connection = ConnectionFlagSpecs();
  // Connection flags before the command.
  std::vector<std::string> flag_args;
  while (k < argc && absl::string_view(argv[k]).substr(0, 2) == "--") {
    const absl::string_view arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      PrintServerUsage(stdout);
      return kExitOk;
    }
    flag_args.emplace_back(arg);
    if (TakesValue(connection, arg)) {
      if (k + 1 >= argc) return PrintError(label, absl::StrCat(arg, " needs a value"), kExitUsage);
      flag_args.emplace_back(argv[++k]);
    }
    ++k;
  }
  if (k >= argc) {
    return PrintError(label,
                      "missing command (register, maps, get, delete, plan, health, render, update, "
                      "watch, validate, plan-fleet)",
                      kExitUsage);
  }
  const std::string name = argv[k++];
  if (name == "help") {
    PrintServerUsage(stdout);
    return kExitOk;
  }
  const ServerCommand* command = FindCommand(name);
  if (command == nullptr) {
    return PrintError(label, absl::StrCat("unknown command '", name, "' (try --server ADDR help)"),
                      kExitUsage);
  }
  const std::string cmd_label = Label(command->name);
  std::vector<FlagSpec> specs = command->flags;
  specs.insert(specs.end(), connection.begin(), connection.end());
  // Positional arguments apart; the rest goes through the flag parser.
  std::vector<std::string> positionals;
  SplitCommandArgs(argc - k, argv + k, specs, &flag_args, &positionals);
  std::vector<char*> parse_argv;
  parse_argv.push_back(const_cast<char*>(command->name));
  for (std::string& a : flag_args) parse_argv.push_back(a.data());
  auto flags = ParsedFlags::Parse(static_cast<int>(parse_argv.size()), parse_argv.data(), 1, specs);
  if (!flags.ok()) return PrintError(cmd_label, flags.status().message(), kExitUsage);
  if (flags->help_requested()) {
    std::printf("usage: dpnav --server ADDR %s %s\n%s", command->name, command->args,
                FlagHelp(specs).c_str());
    return kExitOk;
  }
  if (static_cast<int>(positionals.size()) != command->positionals) {
    return PrintError(
        cmd_label, absl::StrCat("usage: dpnav --server ADDR ", command->name, " ", command->args),
        kExitUsage);
  }
  auto options = ConnectionOptions(*flags, target);
  if (!options.ok()) {
    return PrintError(
        cmd_label, options.status(),
        options.status().code() == absl::StatusCode::kInvalidArgument ? kExitUsage : kExitError);
  }
  // One call per process: retries still help across a replica's restart,
  // but a one-shot command should not queue behind an absent server.
  auto client = Client::Create(*options);
  if (!client.ok()) return PrintError(cmd_label, client.status(), kExitUsage);
  return command->run(**client, *flags, positionals);
}

}  // namespace dpnav::cli
