// `dpnav --server ADDR render`: the picture of a registered map and the paths
// planned on it, drawn by the server (the RenderPath RPC) and written to a
// file; the same picture `dpnav render` draws locally. One JSON line on
// stdout describes it (paths, lengths, outcomes). Runs on the calling thread.
#ifndef DPNAV_CLIENT_CLI_SERVER_RENDER_REMOTE_H_
#define DPNAV_CLIENT_CLI_SERVER_RENDER_REMOTE_H_

#include <string>
#include <vector>

#include "client/cli/args.h"
#include "dpnav/client.h"

namespace dpnav::cli {

// The usage after the command's name, and its flags.
inline constexpr const char* kRemoteRenderArgs =
    "--map-id ID --from X,Y --to X,Y [--planner P[,P...]] --out FILE.svg|FILE.png ...";
std::vector<FlagSpec> RemoteRenderFlagSpecs();

// Exit 0 when the picture was written, 1 when the call or the write failed,
// 2 for bad flags.
int RunRemoteRender(Client& client, const ParsedFlags& flags, const std::vector<std::string>& args);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_SERVER_RENDER_REMOTE_H_
