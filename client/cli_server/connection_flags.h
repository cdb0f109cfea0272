// The flags shared by every tool that talks to a dpnav server (the dpnav
// CLI's server commands and dpnav-loadtest): TLS, bearer token, deadline;
// and the X,Y point flags of the server commands.
// Plain functions: thread-compatible.
#ifndef DPNAV_CLIENT_CLI_SERVER_CONNECTION_FLAGS_H_
#define DPNAV_CLIENT_CLI_SERVER_CONNECTION_FLAGS_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/cli/args.h"
#include "dpnav/client.h"

namespace dpnav::cli {

// --tls-ca FILE, --tls-cert FILE, --tls-key FILE, --tls-server-name NAME,
// --token TOKEN, --deadline-ms MS.
std::vector<FlagSpec> ConnectionFlagSpecs();

// ClientOptions for `target` from those flags. TLS is on when any --tls-*
// flag is given; the token defaults to $DPNAV_TOKEN (keeps it off the
// process list). INVALID_ARGUMENT for malformed values, NOT_FOUND for
// unreadable certificate files.
absl::StatusOr<ClientOptions> ConnectionOptions(const ParsedFlags& flags,
                                                const std::string& target);

// "X,Y" (two finite numbers, spaces allowed) as a point; INVALID_ARGUMENT
// naming `--flag` otherwise.
absl::StatusOr<v1::Point> ParsePointFlag(absl::string_view flag, absl::string_view text);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_SERVER_CONNECTION_FLAGS_H_
