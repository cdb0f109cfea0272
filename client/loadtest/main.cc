// dpnav-loadtest: make a synthetic replay, or replay one (synthetic or
// recorded by `dpnav-server --record`) against a server and report.
//
//   dpnav-loadtest synth --map FILE --requests N --seed S --out REPLAY
//   dpnav-loadtest run --target ADDR --replay REPLAY
//       [--speed X | --rate R | --concurrency C] [--duration SECONDS | --requests N]
//       [--connections K] [--json FILE] [--empty | --floor [--rounds R]]
//       [--update-every-ms T [--update-box X0,Y0,X1,Y1]]
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/mutex.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli_server/connection_flags.h"
#include "client/loadtest/replay.h"
#include "client/loadtest/runner.h"
#include "client/loadtest/synth.h"
#include "client/loadtest/updates.h"
#include "dpnav/client.h"

namespace dpnav::loadtest {
namespace {

using cli::FlagSpec;
using cli::ParsedFlags;
using cli::PrintError;

constexpr int kExitOk = 0;
constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

std::vector<FlagSpec> SynthSpecs() {
  return {
      {"map", "FILE", "the map (.json, .map, .yaml); embedded in the replay"},
      {"requests", "N", "number of PlanPath requests"},
      {"seed", "S", "random seed (the same seed gives the same file)"},
      {"out", "REPLAY", "the replay file to write"},
      {"rate", "R", "recorded arrival rate, requests/s (default 100)"},
      {"uniform", "", "evenly spaced arrivals (default: Poisson)"},
      {"planner", "P", "dp_plus (default), dp, skeleton or visibility"},
      {"robot-radius", "R", "robot radius registered with the map (default 0)"},
  };
}

std::vector<FlagSpec> RunSpecs() {
  std::vector<FlagSpec> specs = {
      {"target", "ADDR", "host:port, dns:///name:port or ipv4:a:p,b:q (round robin)"},
      {"replay", "REPLAY", "from `synth` or the server's --record"},
      {"speed", "X", "replay the recorded timing X times faster (default mode, X=1)"},
      {"rate", "R", "open loop at R requests/s"},
      {"concurrency", "C", "closed loop with C requests in flight"},
      {"duration", "SECONDS", "stop sending after this long"},
      {"requests", "N", "send N requests (the replay repeats); default: the replay once"},
      {"connections", "K", "spread the calls over K connections (default 1)"},
      {"json", "FILE", "also write the report as JSON"},
      {"empty", "", "send the empty RPC (Ping) instead: the floor"},
      {"floor", "", "run the load and then the same load of Ping, alternating"},
      {"rounds", "R", "with --floor: alternate R times (default 1)"},
      {"ping-payload", "BYTES", "payload of each Ping (default 0)"},
      {"ping-via-pool", "", "Ping through the server's planning pool (the hop alone)"},
      {"max-in-flight", "N", "open loop: the most calls in flight (default 10000)"},
      {"no-retry", "",
       "no retries (gRPC's of UNAVAILABLE, a server's CANCELLED and a full queue's "
       "RESOURCE_EXHAUSTED, nor the wait for a reconnect)"},
      {"wait-for-ready", "", "queue calls while no server is reachable"},
      {"lb", "POLICY", "round_robin (default) or pick_first"},
      {"quiet", "", "no progress line"},
      {"update-every-ms", "T", "meanwhile UpdateMap the run's map every T ms (block, clear, ...)"},
      {"update-box", "X0,Y0,X1,Y1",
       "with --update-every-ms: the box, in map coordinates (default: chosen, see README)"},
  };
  for (auto& s : cli::ConnectionFlagSpecs()) specs.push_back(s);
  return specs;
}

void Usage(std::FILE* out) {
  std::fprintf(out,
               "usage:\n"
               "  dpnav-loadtest synth --map FILE --requests N --seed S --out REPLAY\n"
               "  dpnav-loadtest run --target ADDR --replay REPLAY [--speed X | --rate R | "
               "--concurrency C]\n"
               "      [--duration SECONDS | --requests N] [--connections K] [--json FILE]\n"
               "\nsynth flags:\n%s\nrun flags:\n%s",
               cli::FlagHelp(SynthSpecs()).c_str(), cli::FlagHelp(RunSpecs()).c_str());
}

int RunSynth(int argc, char** argv) {
  constexpr char kName[] = "dpnav-loadtest synth";
  auto flags = ParsedFlags::Parse(argc, argv, 2, SynthSpecs());
  if (!flags.ok()) return PrintError(kName, flags.status().message(), kExitUsage);
  if (flags->help_requested()) {
    Usage(stdout);
    return kExitOk;
  }
  SynthOptions options;
  auto map = flags->GetRequired("map");
  if (!map.ok()) return PrintError(kName, map.status().message(), kExitUsage);
  options.map_path = *map;
  auto out = flags->GetRequired("out");
  if (!out.ok()) return PrintError(kName, out.status().message(), kExitUsage);
  auto requests = flags->GetInt("requests", -1);
  if (!requests.ok()) return PrintError(kName, requests.status().message(), kExitUsage);
  if (!flags->Has("requests"))
    return PrintError(kName, "missing required flag --requests", kExitUsage);
  options.requests = *requests;
  auto seed = flags->GetInt("seed", -1);
  if (!seed.ok()) return PrintError(kName, seed.status().message(), kExitUsage);
  if (!flags->Has("seed")) return PrintError(kName, "missing required flag --seed", kExitUsage);
  options.seed = static_cast<uint64_t>(*seed);
  auto rate = flags->GetDouble("rate", 100);
  if (!rate.ok()) return PrintError(kName, rate.status().message(), kExitUsage);
  options.rate = *rate;
  options.poisson = !flags->Has("uniform");
  options.planner = flags->Get("planner").value_or("");
  auto radius = flags->GetDouble("robot-radius", 0);
  if (!radius.ok()) return PrintError(kName, radius.status().message(), kExitUsage);
  options.robot_radius = *radius;

  auto records = Synthesize(options);
  if (!records.ok()) {
    const bool usage = records.status().code() == absl::StatusCode::kInvalidArgument &&
                       absl::StrContains(records.status().message(), "--");
    return PrintError(kName, records.status(), usage ? kExitUsage : kExitError);
  }
  if (absl::Status s = WriteReplay(*out, *records); !s.ok()) {
    return PrintError(kName, s, kExitError);
  }
  std::fprintf(stderr, "dpnav-loadtest synth: wrote %lld requests on %s to %s\n",
               static_cast<long long>(options.requests), options.map_path.c_str(), out->c_str());
  return kExitOk;
}

nlohmann::ordered_json Ratio(const RunReport& plan, const RunReport& floor) {
  auto ratio = [](double a, double b) {
    return b > 0 ? nlohmann::ordered_json(std::round(a / b * 1000) / 1000)
                 : nlohmann::ordered_json(nullptr);
  };
  const Histogram& p = plan.latency_ns;
  const Histogram& f = floor.latency_ns;
  return {
      {"throughput", ratio(plan.throughput_rps(), floor.throughput_rps())},
      {"p50", ratio(static_cast<double>(p.Quantile(0.5)), static_cast<double>(f.Quantile(0.5)))},
      {"p99", ratio(static_cast<double>(p.Quantile(0.99)), static_cast<double>(f.Quantile(0.99)))}};
}

// What `run` does beyond RunOptions: the connections, and --floor's rounds.
struct RunSettings {
  RunOptions run;
  int64_t connections = 1;
  bool floor = false;
  int64_t rounds = 1;
  double update_every_ms = 0;  // > 0: map updates during the run.
  std::optional<v1::Rectangle> update_box;
};

// --update-every-ms and --update-box checked.
absl::Status ParseUpdateSettings(const ParsedFlags& flags, RunSettings* settings) {
  if (!flags.Has("update-every-ms")) {
    if (flags.Has("update-box")) {
      return absl::InvalidArgumentError("--update-box needs --update-every-ms");
    }
    return absl::OkStatus();
  }
  auto every = flags.GetDouble("update-every-ms", 0);
  if (!every.ok()) return absl::InvalidArgumentError(every.status().message());
  if (!(*every > 0) || !(*every <= 3600000)) {
    return absl::InvalidArgumentError("--update-every-ms must be in (0, 3600000]");
  }
  if (flags.Has("empty") || flags.Has("floor")) {
    return absl::InvalidArgumentError("--update-every-ms needs plans: not with --empty or --floor");
  }
  settings->update_every_ms = *every;
  if (auto text = flags.Get("update-box")) {
    auto box = ParseUpdateBox(*text);
    if (!box.ok()) return box.status();
    settings->update_box = *box;
  }
  return absl::OkStatus();
}

// The run flags checked (every error is a usage error).
absl::StatusOr<RunSettings> ParseRunSettings(const ParsedFlags& flags) {
  RunSettings settings;
  RunOptions& run = settings.run;
  const int modes = flags.Has("speed") + flags.Has("rate") + flags.Has("concurrency");
  if (modes > 1) {
    return absl::InvalidArgumentError("--speed, --rate and --concurrency are exclusive");
  }
  if (flags.Has("duration") && flags.Has("requests")) {
    return absl::InvalidArgumentError("--duration and --requests are exclusive");
  }
  if (flags.Has("empty") && flags.Has("floor")) {
    return absl::InvalidArgumentError("--empty and --floor are exclusive");
  }
  auto speed = flags.GetDouble("speed", 1);
  auto rate = flags.GetDouble("rate", 0);
  auto concurrency = flags.GetInt("concurrency", 1);
  auto duration = flags.GetDouble("duration", 0);
  auto requests = flags.GetInt("requests", 0);
  auto connections = flags.GetInt("connections", 1);
  auto rounds = flags.GetInt("rounds", 1);
  auto payload = flags.GetInt("ping-payload", 0);
  auto max_in_flight = flags.GetInt("max-in-flight", 10000);
  for (const absl::Status& s :
       {speed.status(), rate.status(), concurrency.status(), duration.status(), requests.status(),
        connections.status(), rounds.status(), payload.status(), max_in_flight.status()}) {
    if (!s.ok()) return absl::InvalidArgumentError(s.message());
  }
  if (flags.Has("rate")) {
    run.mode = RunOptions::Mode::kRate;
    if (!(*rate > 0)) return absl::InvalidArgumentError("--rate must be > 0");
  } else if (flags.Has("concurrency")) {
    run.mode = RunOptions::Mode::kClosed;
    if (*concurrency < 1 || *concurrency > 100000) {
      return absl::InvalidArgumentError("--concurrency must be in [1, 100000]");
    }
  } else if (!(*speed > 0)) {
    return absl::InvalidArgumentError("--speed must be > 0");
  }
  if (flags.Has("duration") && !(*duration > 0)) {
    return absl::InvalidArgumentError("--duration must be > 0");
  }
  if (flags.Has("requests") && *requests < 1) {
    return absl::InvalidArgumentError("--requests must be >= 1");
  }
  if (*connections < 1 || *connections > 1024) {
    return absl::InvalidArgumentError("--connections must be in [1, 1024]");
  }
  if (*rounds < 1 || *rounds > 1000)
    return absl::InvalidArgumentError("--rounds must be in [1, 1000]");
  if (*payload < 0 || *payload > (1 << 20)) {
    return absl::InvalidArgumentError("--ping-payload must be in [0, 1048576]");
  }
  if (*max_in_flight < 1) return absl::InvalidArgumentError("--max-in-flight must be >= 1");
  run.speed = *speed;
  run.rate = *rate;
  run.concurrency = static_cast<int>(*concurrency);
  run.duration_s = *duration;
  run.requests = *requests;
  run.empty = flags.Has("empty");
  run.ping_payload_bytes = static_cast<int>(*payload);
  run.ping_via_pool = flags.Has("ping-via-pool");
  run.max_in_flight = *max_in_flight;
  run.progress = !flags.Has("quiet");
  settings.connections = *connections;
  settings.floor = flags.Has("floor");
  settings.rounds = *rounds;
  if (absl::Status s = ParseUpdateSettings(flags, &settings); !s.ok()) return s;
  return settings;
}

// The replay's maps registered (not measured), binding the requests to them.
absl::Status RegisterReplayMaps(Client& client, Replay* replay) {
  for (size_t m = 0; m < replay->maps.size(); ++m) {
    auto registered = client.RegisterMap(replay->maps[m]);
    if (!registered.ok()) {
      return absl::UnknownError(absl::StrCat("registering the replay's map ", m, " ('",
                                             replay->maps[m].map().name(),
                                             "'): ", registered.status().ToString()));
    }
    BindMapId(replay, static_cast<int>(m), registered->map_id());
    std::fprintf(stderr, "dpnav-loadtest: map '%s' registered as %s\n",
                 replay->maps[m].map().name().c_str(), registered->map_id().c_str());
  }
  return absl::OkStatus();
}

struct RunReports {
  RunReport plan;
  RunReport floor;                      // With --floor only.
  std::optional<UpdateReport> updates;  // With --update-every-ms only.
};

// The map updates of a run; `updater` (destroyed first) uses `live`.
struct Updates {
  std::unique_ptr<LiveMapClient> live;
  std::unique_ptr<MapUpdater> updater;
};

// The run's map is the first request's (after binding): its box checked
// against the map's bounds (INVALID_ARGUMENT) or chosen, and the updater made.
absl::StatusOr<Updates> PrepareUpdates(Client& client, const ClientOptions& client_options,
                                       const Replay& replay, const RunSettings& settings) {
  const ReplayRequest& first = replay.requests.front();
  if (!first.plan_path) return absl::UnknownError("--update-every-ms needs PlanPath requests");
  const std::string& map_id = first.plan_path->map_id();
  auto map = client.GetMap(map_id);
  if (!map.ok()) {
    return absl::UnknownError(
        absl::StrCat("the run's map ", map_id, ": ", map.status().ToString()));
  }
  v1::Rectangle box;
  if (settings.update_box) {
    if (absl::Status s = CheckBoxMeetsMap(*settings.update_box, map->info()); !s.ok()) return s;
    box = *settings.update_box;
  } else {
    auto chosen = ChooseUpdateBox(client, map->info(), replay.requests);
    if (!chosen.ok()) return absl::UnknownError(chosen.status().message());
    box = *chosen;
  }
  auto live = LiveMapClient::Create(client_options);
  if (!live.ok()) return absl::UnknownError(live.status().ToString());
  Updates updates;
  updates.live = *std::move(live);
  updates.updater =
      std::make_unique<MapUpdater>(*updates.live, map_id, box, settings.update_every_ms);
  return updates;
}

// The load (and with --floor, the same load of Ping), round after round.
absl::StatusOr<RunReports> RunRounds(Client& client, const std::vector<ReplayRequest>& requests,
                                     const RunSettings& settings) {
  const RunOptions& run = settings.run;
  RunReports reports;
  if (run.updater != nullptr) run.updater->Start();
  for (int64_t round = 0; round < (settings.floor ? settings.rounds : 1); ++round) {
    RunOptions phase = run;
    phase.label = run.empty ? "empty" : "plan";
    auto r = RunLoad(client, requests, phase);
    if (!r.ok()) return r.status();
    if (round == 0) {
      reports.plan = *std::move(r);
    } else {
      reports.plan.Merge(*r);
    }
    if (!settings.floor) break;
    phase.empty = true;
    phase.label = "floor";
    auto f = RunLoad(client, requests, phase);
    if (!f.ok()) return f.status();
    if (round == 0) {
      reports.floor = *std::move(f);
    } else {
      reports.floor.Merge(*f);
    }
  }
  if (run.updater != nullptr) {
    run.updater->Stop();
    reports.updates = run.updater->Report();
  }
  return reports;
}

void PrintReports(const RunSettings& settings, const std::string& target,
                  const RunReports& reports) {
  const RunOptions& run = settings.run;
  std::string mode_text = run.mode == RunOptions::Mode::kClosed
                              ? absl::StrCat("closed loop, concurrency ", run.concurrency)
                          : run.mode == RunOptions::Mode::kRate
                              ? absl::StrCat("open loop at ", run.rate, " req/s")
                              : absl::StrCat("recorded timing x", run.speed);
  std::printf("dpnav-loadtest: %s, %lld connection(s), target %s%s\n", mode_text.c_str(),
              static_cast<long long>(settings.connections), target.c_str(),
              run.empty ? " (empty RPC: Ping)" : "");
  std::printf("%s", ReportText(reports.plan).c_str());
  if (settings.floor) {
    std::printf("\nfloor (Ping, same mode, alternating %lld round(s)):\n%s",
                static_cast<long long>(settings.rounds), ReportText(reports.floor).c_str());
    nlohmann::ordered_json ratio = Ratio(reports.plan, reports.floor);
    std::printf("plan / floor: throughput %s, p50 %s, p99 %s\n", ratio["throughput"].dump().c_str(),
                ratio["p50"].dump().c_str(), ratio["p99"].dump().c_str());
  }
  if (reports.updates) std::printf("%s", UpdatesText(*reports.updates).c_str());
  std::fflush(stdout);
}

absl::Status WriteJsonReport(const std::string& json_path, const RunSettings& settings,
                             const std::string& target, const RunReports& reports) {
  const RunOptions& run = settings.run;
  nlohmann::ordered_json j = ReportJson(reports.plan);
  j["target"] = target;
  j["connections"] = settings.connections;
  if (run.mode == RunOptions::Mode::kClosed) j["concurrency"] = run.concurrency;
  if (run.mode == RunOptions::Mode::kRate) j["rate"] = run.rate;
  if (run.mode == RunOptions::Mode::kReplay) j["speed"] = run.speed;
  j["empty_rpc"] = run.empty;
  if (settings.floor) {
    j["rounds"] = settings.rounds;
    j["floor"] = ReportJson(reports.floor);
    j["floor_ratio"] = Ratio(reports.plan, reports.floor);
  }
  if (reports.updates) j["updates"] = UpdatesJson(*reports.updates);
  std::ofstream out(json_path);
  out << cli::JsonText(j) << "\n";
  out.close();
  if (!out) return absl::UnknownError(absl::StrCat("cannot write ", json_path));
  return absl::OkStatus();
}

int RunRun(int argc, char** argv) {
  constexpr char kName[] = "dpnav-loadtest run";
  auto flags = ParsedFlags::Parse(argc, argv, 2, RunSpecs());
  if (!flags.ok()) return PrintError(kName, flags.status().message(), kExitUsage);
  if (flags->help_requested()) {
    Usage(stdout);
    return kExitOk;
  }
  auto target = flags->GetRequired("target");
  if (!target.ok()) return PrintError(kName, target.status().message(), kExitUsage);
  auto replay_path = flags->GetRequired("replay");
  if (!replay_path.ok()) return PrintError(kName, replay_path.status().message(), kExitUsage);
  absl::StatusOr<RunSettings> settings = ParseRunSettings(*flags);
  if (!settings.ok()) return PrintError(kName, settings.status().message(), kExitUsage);

  auto client_options = cli::ConnectionOptions(*flags, *target);
  if (!client_options.ok()) {
    return PrintError(kName, client_options.status(),
                      client_options.status().code() == absl::StatusCode::kInvalidArgument
                          ? kExitUsage
                          : kExitError);
  }
  client_options->channels = static_cast<int>(settings->connections);
  client_options->wait_for_ready = flags->Has("wait-for-ready");
  if (flags->Has("no-retry")) {
    client_options->retry.max_attempts = 1;
    client_options->reconnect_wait = absl::ZeroDuration();
  }
  if (auto lb = flags->Get("lb")) client_options->lb_policy = *lb;

  auto replay = ReadReplay(*replay_path);
  if (!replay.ok()) return PrintError(kName, replay.status(), kExitError);
  if (replay->torn_tail) {
    std::fprintf(stderr, "dpnav-loadtest: warning: %s ends inside a record (ignored)\n",
                 replay_path->c_str());
  }
  if (replay->requests.empty() && !settings->run.empty) {
    return PrintError(kName, absl::StrCat(*replay_path, " holds no requests"), kExitError);
  }
  auto client = Client::Create(*client_options);
  if (!client.ok()) return PrintError(kName, client.status(), kExitUsage);
  if (absl::Status s = RegisterReplayMaps(**client, &*replay); !s.ok()) {
    return PrintError(kName, s.message(), kExitError);
  }
  Updates updates;
  if (settings->update_every_ms > 0) {
    auto prepared = PrepareUpdates(**client, *client_options, *replay, *settings);
    if (!prepared.ok()) {
      const bool usage = prepared.status().code() == absl::StatusCode::kInvalidArgument;
      return PrintError(kName, prepared.status().message(), usage ? kExitUsage : kExitError);
    }
    updates = *std::move(prepared);
    settings->run.updater = updates.updater.get();
  }

  auto reports = RunRounds(**client, replay->requests, *settings);
  if (!reports.ok()) return PrintError(kName, reports.status(), kExitUsage);
  PrintReports(*settings, *target, *reports);
  if (auto json_path = flags->Get("json")) {
    absl::Status written = WriteJsonReport(*json_path, *settings, *target, *reports);
    if (!written.ok()) return PrintError(kName, written.message(), kExitError);
  }
  return kExitOk;
}

}  // namespace
}  // namespace dpnav::loadtest

int main(int argc, char** argv) {
  using dpnav::loadtest::kExitUsage;
  // Debian's Abseil (no NDEBUG) tracks lock order on every absl::Mutex use,
  // gRPC's included: CPU the load generator would take from the server.
  absl::SetMutexDeadlockDetectionMode(absl::OnDeadlockCycle::kIgnore);
  if (argc < 2) {
    dpnav::loadtest::Usage(stderr);
    return kExitUsage;
  }
  const std::string cmd = argv[1];
  if (cmd == "synth") return dpnav::loadtest::RunSynth(argc, argv);
  if (cmd == "run") return dpnav::loadtest::RunRun(argc, argv);
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    dpnav::loadtest::Usage(stdout);
    return dpnav::loadtest::kExitOk;
  }
  return dpnav::cli::PrintError(
      "dpnav-loadtest", absl::StrCat("unknown command '", cmd, "' (synth or run)"), kExitUsage);
}
