// `dpnav --server ADDR plan-fleet`: the first N robots of a scenario file
// planned by the server (the PlanFleet RPC) on a registered map, printed in
// `dpnav plan-fleet`'s format: one JSON line per robot, then the summary line
// (stdout), and one line of the server's other figures (stderr). Runs on the
// calling thread.
#ifndef DPNAV_CLIENT_CLI_SERVER_PLAN_FLEET_REMOTE_H_
#define DPNAV_CLIENT_CLI_SERVER_PLAN_FLEET_REMOTE_H_

#include <string>
#include <vector>

#include "client/cli/args.h"
#include "dpnav/client.h"

namespace dpnav::cli {

// The usage after the command's name, and its flags.
inline constexpr const char* kRemotePlanFleetArgs =
    "--map-id ID --scen FILE --agents N [--radius R] [--speed V] [--time-limit S] [--seed S] "
    "[--world-coordinates] [--no-lower-bound]";
std::vector<FlagSpec> RemotePlanFleetFlagSpecs();

// Exit 0 when the call answered (even if robots failed), 1 when it failed or
// the scenario is unreadable, 2 for bad flags.
int RunRemotePlanFleet(Client& client, const ParsedFlags& flags,
                       const std::vector<std::string>& args);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_SERVER_PLAN_FLEET_REMOTE_H_
