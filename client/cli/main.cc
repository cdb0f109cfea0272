// dpnav: the command-line tool. `dpnav <command> [flags]`; `dpnav help`
// lists the commands. Dispatches to the functions of client/cli/commands.h.
#include <cstdio>
#include <cstring>
#include <string>

#include "client/cli/commands.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int argc, char** argv);
  const char* summary;
};

// One line per command (keep sorted by name).
constexpr Command kCommands[] = {
    {"paper-tables", dpnav::cli::RunPaperTables,
     "reproduce the paper's Tables 1 and 2 on a folder of rectangle worlds"},
    {"plan-batch", dpnav::cli::RunPlanBatch,
     "plan every query of a scenario file on a map file (JSON lines out)"},
    {"plan-fleet", dpnav::cli::RunPlanFleet,
     "conflict-free timed paths for the first N robots of a scenario (JSON lines out)"},
    {"plan-tours", dpnav::cli::RunPlanTours,
     "plan waypoint tours (JSON lines) on a map file (JSON lines out)"},
    {"render", dpnav::cli::RunRender,
     "draw a map, its skeleton graph and planned paths as SVG (and PNG)"},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav <command> [flags]   (dpnav <command> --help for its flags)\n\n"
               "commands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-14s %s\n", c.name, c.summary);
#if defined(DPNAV_CLI_WITH_SERVER) && DPNAV_CLI_WITH_SERVER
  std::fprintf(out, "  --server ADDR <command> ...  talk to a dpnav server (--server ADDR help)\n");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return dpnav::cli::kExitUsage;
  }
  const std::string cmd = argv[1];
  if (cmd == "help" || cmd == "--help" || cmd == "-h") {
    PrintUsage(stdout);
    return dpnav::cli::kExitOk;
  }
  if (cmd == "--server" || cmd.rfind("--server=", 0) == 0) {
#if defined(DPNAV_CLI_WITH_SERVER) && DPNAV_CLI_WITH_SERVER
    return dpnav::cli::RunServerCommand(argc - 1, argv + 1);
#else
    std::fprintf(stderr, "dpnav: error: this dpnav was built without the server commands\n");
    return dpnav::cli::kExitUsage;
#endif
  }
  for (const Command& c : kCommands) {
    if (cmd == c.name) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "dpnav: error: unknown command '%s' (try 'dpnav help')\n", cmd.c_str());
  return dpnav::cli::kExitUsage;
}
