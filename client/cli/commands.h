// The dpnav CLI's subcommands. main.cc dispatches `dpnav <command> ...` to
// these; each gets argv with argv[0] = the command's name and returns the
// process exit code (see kExit*). Each command runs on the calling thread.
//
// Adding a command: declare its Run function here, define it in its own .cc
// file in client/cli/ (the folder's .cc files are built into `dpnav`), and add
// one line to the table in main.cc.
//
// Server commands (`dpnav --server ADDR <register|maps|plan|health> ...`) are
// defined by client/ (not built here): when the target is compiled with
// DPNAV_CLI_WITH_SERVER=1, main.cc hands `--server ...` to RunServerCommand
// with argv[0] = "--server".
#ifndef DPNAV_CLIENT_CLI_COMMANDS_H_
#define DPNAV_CLIENT_CLI_COMMANDS_H_

namespace dpnav::cli {

// Exit codes shared by every command.
inline constexpr int kExitOk = 0;     // It ran (some queries may have failed).
inline constexpr int kExitError = 1;  // Unreadable or malformed input, or a failure.
inline constexpr int kExitUsage = 2;  // Bad flags or arguments.

// dpnav plan-batch --map FILE --scen FILE [--planner P] [--robot-radius R]
//   [--window W] [--cell C] [--limit N] [--unknown-is-free]
int RunPlanBatch(int argc, char** argv);

// dpnav plan-fleet --map FILE --scen FILE --agents N [--radius R] [--speed V]
//   [--time-limit SECONDS] [--seed S] [--unknown-is-free] [--svg FILE]
int RunPlanFleet(int argc, char** argv);
// dpnav plan-tours --map FILE --tours FILE [--planner P] [--min-clearance C]
//   [--robot-radius R] [--limit N] [--unknown-is-free]
int RunPlanTours(int argc, char** argv);

// dpnav paper-tables --worlds DIR [--window W] [--cell C]
int RunPaperTables(int argc, char** argv);

// dpnav render --map FILE [--scen FILE --id K | --from X,Y --to X,Y] --out FILE.svg ...
// (client/cli/render_command.h)
int RunRender(int argc, char** argv);

#if defined(DPNAV_CLI_WITH_SERVER) && DPNAV_CLI_WITH_SERVER
int RunServerCommand(int argc, char** argv);
#endif

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_COMMANDS_H_
