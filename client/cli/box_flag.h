// The `X0,Y0,X1,Y1` box of the CLI's --block and --clear flags, parsed once
// for the local commands (plan-batch) and the server ones (update).
// Stateless; thread-safe.
#ifndef DPNAV_CLIENT_CLI_BOX_FLAG_H_
#define DPNAV_CLIENT_CLI_BOX_FLAG_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/geometry.h"

namespace dpnav::cli {

// Four finite numbers with X0 < X1 and Y0 < Y1; else INVALID_ARGUMENT naming
// `--flag` and quoting `text`.
absl::StatusOr<Box> ParseBoxFlag(absl::string_view flag, absl::string_view text);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_BOX_FLAG_H_
