// dpnav-server: the path-planning gRPC service (see server/server.h).
//
//   dpnav-server --port 50051 --map-store /var/lib/dpnav
//
// Every flag may also be set by an environment variable DPNAV_<NAME> (e.g.
// DPNAV_MAP_STORE) for containers; the command line wins. Flags are written
// with dashes or underscores (--map-store = --map_store).
//
// Signals: SIGTERM / SIGINT start a graceful shutdown (health NOT_SERVING,
// optional --lame-duck wait, stop accepting, drain within --shutdown-grace,
// exit 0); a second signal exits at once with status 2. Signals are taken
// by sigwait() in the main thread, never handled asynchronously.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/reflection.h"
#include "absl/flags/usage.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/time/clock.h"
#include "server/byte_size.h"
#include "server/server.h"
#include "spdlog/spdlog.h"

using dpnav::server::ByteSize;

ABSL_FLAG(int, port, 50051, "gRPC port; 0 picks a free one (see --port-file)");
ABSL_FLAG(std::string, listen, "127.0.0.1",
          "address to listen on: 127.0.0.1 (default, loopback only), ::1, 0.0.0.0 or [::]");
ABSL_FLAG(std::string, port_file, "",
          "write the bound gRPC port to this file once serving (for scripts and tests)");
ABSL_FLAG(std::string, map_store, "",
          "directory holding registered maps (shared by replicas); empty: memory only");
ABSL_FLAG(ByteSize, cache_bytes, ByteSize{uint64_t{1} << 30},
          "bound on the memory of prepared maps (LRU eviction), e.g. 512Mi, 2G");
ABSL_FLAG(int, workers, 0, "planning worker threads; 0: one per hardware thread");
ABSL_FLAG(int, queue, 64,
          "planning calls that may wait for a worker; more are refused RESOURCE_EXHAUSTED");
ABSL_FLAG(int, admin_workers, 2, "threads for RegisterMap / GetMap / ListMaps / DeleteMap");
ABSL_FLAG(absl::Duration, shutdown_grace, absl::Seconds(10),
          "on SIGTERM, time given to in-flight calls before they are cancelled");
ABSL_FLAG(absl::Duration, lame_duck, absl::ZeroDuration(),
          "on SIGTERM, time to report NOT_SERVING (refusing new calls) before stopping, so "
          "load balancers move away first");
ABSL_FLAG(int, watch_poll_ms, 200,
          "WatchMap: how often (ms, 10..60000) expiries and the shared store are polled");
ABSL_FLAG(int, metrics_port, 0, "Prometheus metrics at http://LISTEN:PORT/metrics; 0: off");
ABSL_FLAG(std::string, record, "",
          "append every PlanPath/PlanPaths request (length-delimited "
          "dpnav.v1.RecordedRequest) to this file");
ABSL_FLAG(int, max_batch, 1000, "most queries in one PlanPaths call");
ABSL_FLAG(int, max_concurrent_streams, 256,
          "most calls one client connection may have open at once (the rest wait in the client)");
ABSL_FLAG(ByteSize, max_message_bytes, ByteSize{uint64_t{64} << 20},
          "largest request message accepted");
ABSL_FLAG(int64_t, max_map_cells, int64_t{1} << 24,
          "largest grid (cells), and largest raster a rectangle world may ask for");
ABSL_FLAG(int, max_path_points, 100000, "most points in one ValidatePath call");
ABSL_FLAG(std::string, auth_token, "",
          "when set, RegisterMap and DeleteMap (every PathPlanner RPC with --auth-all-rpcs) need "
          "'authorization: Bearer <token>' metadata");
ABSL_FLAG(bool, auth_all_rpcs, false,
          "with --auth-token: every PathPlanner RPC needs the token, not only RegisterMap and "
          "DeleteMap (health checks and reflection stay open)");
ABSL_FLAG(std::string, tls_cert, "", "PEM server certificate (chain); enables TLS");
ABSL_FLAG(std::string, tls_key, "", "PEM private key of --tls-cert");
ABSL_FLAG(std::string, tls_client_ca, "",
          "PEM CA bundle; when set, clients must present a certificate it signed (mutual TLS)");
ABSL_FLAG(std::string, log_level, "info", "trace, debug (one line per request), info, warn, error");

namespace {

constexpr absl::string_view kThisFile = "server/main.cc";

std::vector<absl::CommandLineFlag*> OurFlags() {
  std::vector<absl::CommandLineFlag*> flags;
  for (const auto& [name, flag] : absl::GetAllFlags()) {
    if (absl::EndsWith(flag->Filename(), kThisFile)) flags.push_back(flag);
  }
  std::sort(flags.begin(), flags.end(), [](auto* a, auto* b) { return a->Name() < b->Name(); });
  return flags;
}

std::string Dashed(absl::string_view name) { return absl::StrReplaceAll(name, {{"_", "-"}}); }
std::string EnvName(absl::string_view name) {
  return absl::StrCat("DPNAV_", absl::AsciiStrToUpper(name));
}

void PrintHelp() {
  std::cout << "dpnav-server: the dpnav path-planning gRPC service.\n\n"
               "Usage: dpnav-server [--flag=value ...]\n"
               "Each flag may also come from the environment variable shown (the command line "
               "wins).\n\nFlags:\n";
  for (absl::CommandLineFlag* f : OurFlags()) {
    std::cout << "  --" << Dashed(f->Name()) << "  (env " << EnvName(f->Name()) << ", default \""
              << f->DefaultValue() << "\")\n      " << f->Help() << "\n";
  }
  std::cout << "\n  --help  this text; --helpfull lists every library flag too.\n";
}

// "--map-store=x" -> "--map_store=x": absl flags are identifiers.
std::vector<char*> NormalizeArgs(int argc, char** argv, std::vector<std::string>* storage) {
  storage->reserve(argc);
  for (int k = 0; k < argc; ++k) {
    std::string a = argv[k];
    if (k > 0 && absl::StartsWith(a, "--") && a.size() > 2) {
      const size_t eq = a.find('=');
      std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
      std::replace(name.begin(), name.end(), '-', '_');
      a = absl::StrCat("--", name, eq == std::string::npos ? "" : a.substr(eq));
    }
    storage->push_back(std::move(a));
  }
  std::vector<char*> out;
  for (std::string& s : *storage) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

// DPNAV_<NAME> for each of our flags, applied before the command line.
bool ApplyEnvironment() {
  for (absl::CommandLineFlag* f : OurFlags()) {
    const char* value = std::getenv(EnvName(f->Name()).c_str());
    if (value == nullptr) continue;
    std::string error;
    if (!f->ParseFrom(value, &error)) {
      std::cerr << "dpnav-server: " << EnvName(f->Name()) << "='" << value << "': " << error
                << "\n";
      return false;
    }
  }
  return true;
}

bool WritePortFile(const std::string& path, int port) {
  const std::string tmp = absl::StrCat(path, ".tmp.", ::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << port << "\n";
    if (!out.flush()) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

// The server's options from the parsed flags.
dpnav::server::ServerOptions ServerOptionsFromFlags() {
  dpnav::server::ServerOptions o;
  o.listen = absl::GetFlag(FLAGS_listen);
  o.port = absl::GetFlag(FLAGS_port);
  o.map_store = absl::GetFlag(FLAGS_map_store);
  o.cache_bytes = absl::GetFlag(FLAGS_cache_bytes).bytes;
  o.workers = absl::GetFlag(FLAGS_workers);
  o.queue = static_cast<size_t>(std::max(0, absl::GetFlag(FLAGS_queue)));
  o.admin_workers = absl::GetFlag(FLAGS_admin_workers);
  o.watch_poll_interval =
      absl::Milliseconds(std::clamp(absl::GetFlag(FLAGS_watch_poll_ms), 10, 60000));
  o.shutdown_grace = absl::GetFlag(FLAGS_shutdown_grace);
  const int metrics_port = absl::GetFlag(FLAGS_metrics_port);
  o.metrics_port = metrics_port == 0 ? -1 : metrics_port;
  o.record_path = absl::GetFlag(FLAGS_record);
  o.max_batch = absl::GetFlag(FLAGS_max_batch);
  o.max_concurrent_streams = std::max(1, absl::GetFlag(FLAGS_max_concurrent_streams));
  o.max_message_bytes =
      static_cast<int>(std::min<uint64_t>(absl::GetFlag(FLAGS_max_message_bytes).bytes, INT32_MAX));
  o.max_map_cells = absl::GetFlag(FLAGS_max_map_cells);
  o.max_path_points = static_cast<size_t>(std::max(2, absl::GetFlag(FLAGS_max_path_points)));
  o.auth_token = absl::GetFlag(FLAGS_auth_token);
  o.auth_all_rpcs = absl::GetFlag(FLAGS_auth_all_rpcs);
  o.tls_cert = absl::GetFlag(FLAGS_tls_cert);
  o.tls_key = absl::GetFlag(FLAGS_tls_key);
  o.tls_client_ca = absl::GetFlag(FLAGS_tls_client_ca);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  // Block the shutdown signals before any thread starts, so every thread
  // inherits the mask and only sigwait() below receives them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  for (int k = 1; k < argc; ++k) {
    const absl::string_view a = argv[k];
    if (a == "--help" || a == "-h" || a == "-help" || a == "--help=true") {
      PrintHelp();
      return 0;
    }
  }
  absl::SetProgramUsageMessage("the dpnav path-planning gRPC service (see --help)");
  if (!ApplyEnvironment()) return 2;
  std::vector<std::string> storage;
  std::vector<char*> args = NormalizeArgs(argc, argv, &storage);
  const std::vector<char*> rest =
      absl::ParseCommandLine(static_cast<int>(args.size()) - 1, args.data());
  if (rest.size() > 1) {
    std::cerr << "dpnav-server: unexpected argument '" << rest[1] << "' (see --help)\n";
    return 2;
  }

  const spdlog::level::level_enum level = spdlog::level::from_str(absl::GetFlag(FLAGS_log_level));
  if (level == spdlog::level::off && absl::GetFlag(FLAGS_log_level) != "off") {
    std::cerr << "dpnav-server: unknown --log-level '" << absl::GetFlag(FLAGS_log_level) << "'\n";
    return 2;
  }
  spdlog::set_level(level);

  const dpnav::server::ServerOptions o = ServerOptionsFromFlags();
  dpnav::server::Server server(o);
  if (absl::Status s = server.Listen(); !s.ok()) {
    spdlog::critical("cannot start: {}", s.ToString());
    return 1;
  }
  if (absl::Status s = server.LoadStore(); !s.ok()) {
    spdlog::critical("cannot load the map store: {}", s.ToString());
    return 1;
  }
  // Written once serving, so a script that waits for the file can call at once.
  const std::string port_file = absl::GetFlag(FLAGS_port_file);
  if (!port_file.empty() && !WritePortFile(port_file, server.port())) {
    spdlog::critical("cannot write --port-file {}", port_file);
    return 1;
  }
  spdlog::info("serving");

  int sig = 0;
  while (sigwait(&signals, &sig) != 0) {
  }
  spdlog::info("received {}; shutting down", sig == SIGTERM ? "SIGTERM" : "SIGINT");
  // A second signal means "now".
  std::thread([signals] {
    int again = 0;
    while (sigwait(&signals, &again) != 0) {
    }
    spdlog::warn("second signal: exiting without draining");
    std::_Exit(2);
  }).detach();
  server.BeginShutdown();
  const absl::Duration lame_duck = absl::GetFlag(FLAGS_lame_duck);
  if (lame_duck > absl::ZeroDuration()) absl::SleepFor(lame_duck);
  server.Shutdown();
  spdlog::default_logger()->flush();
  return 0;
}
