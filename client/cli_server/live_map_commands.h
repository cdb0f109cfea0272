// The dpnav CLI's live-map commands (server commands, run through
// server_commands.cc):
//
//   dpnav --server ADDR update --map ID [--block X0,Y0,X1,Y1]... [--clear ...] [--ttl S]
//   dpnav --server ADDR watch --map ID [--count N] [--for-ms MS]
//   dpnav --server ADDR validate --map ID --path FILE
//
// update prints the new version's id; watch prints one JSON object per event
// (the first is "watching"); validate prints one JSON object and exits 1 when
// the path is not valid on that map. A path file holds one point per line,
// "X,Y" or "X Y"; blank lines and lines starting with '#' are skipped.
// Plain functions: thread-compatible.
#ifndef DPNAV_CLIENT_CLI_SERVER_LIVE_MAP_COMMANDS_H_
#define DPNAV_CLIENT_CLI_SERVER_LIVE_MAP_COMMANDS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/cli/args.h"
#include "dpnav/client.h"

namespace dpnav::cli {

inline constexpr const char* kUpdateArgs =
    "--map ID [--block X0,Y0,X1,Y1]... [--clear X0,Y0,X1,Y1]... [--ttl SECONDS]";
inline constexpr const char* kWatchArgs = "--map ID [--count N] [--for-ms MS]";
inline constexpr const char* kValidateArgs = "--map ID --path FILE";

std::vector<FlagSpec> UpdateFlagSpecs();
std::vector<FlagSpec> WatchFlagSpecs();
std::vector<FlagSpec> ValidateFlagSpecs();

int RunUpdate(Client& client, const ParsedFlags& flags, const std::vector<std::string>& args);
int RunWatch(Client& client, const ParsedFlags& flags, const std::vector<std::string>& args);
int RunValidate(Client& client, const ParsedFlags& flags, const std::vector<std::string>& args);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_SERVER_LIVE_MAP_COMMANDS_H_
