// Helpers shared by the dpnav CLI commands: one-line errors, JSON output and
// writing output files.
// Functions write to the process's stdout/stderr: call from one thread.
#ifndef DPNAV_CLIENT_CLI_CLI_UTIL_H_
#define DPNAV_CLIENT_CLI_CLI_UTIL_H_

#include <cstdio>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "nlohmann/json.hpp"

namespace dpnav::cli {

// Prints "dpnav <command>: error: <message>" as ONE line on stderr (newlines
// in the message become spaces) and returns `exit_code`.
int PrintError(absl::string_view command, absl::string_view message, int exit_code);
int PrintError(absl::string_view command, const absl::Status& status, int exit_code);

// Writes `bytes` to `path` (created or truncated). PERMISSION_DENIED when it
// cannot be opened, DATA_LOSS when writing fails.
absl::Status WriteFileBytes(const std::string& path, absl::string_view bytes);

// Compact JSON text of `j` with invalid UTF-8 replaced (never throws) and
// doubles in shortest round-trip form (non-finite ones become null).
std::string JsonText(const nlohmann::ordered_json& j);
// Writes JsonText(j) and a newline to `out`.
void WriteJsonLine(std::FILE* out, const nlohmann::ordered_json& j);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_CLI_UTIL_H_
