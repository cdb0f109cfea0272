#include "client/cli/cli_util.h"

#include <algorithm>
#include <fstream>

#include "absl/strings/str_cat.h"

namespace dpnav::cli {

int PrintError(absl::string_view command, absl::string_view message, int exit_code) {
  std::string line = absl::StrCat("dpnav ", command, ": error: ", message);
  std::replace_if(
      line.begin(), line.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  return exit_code;
}

int PrintError(absl::string_view command, const absl::Status& status, int exit_code) {
  return PrintError(command,
                    absl::StrCat(absl::StatusCodeToString(status.code()), ": ", status.message()),
                    exit_code);
}

absl::Status WriteFileBytes(const std::string& path, absl::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return absl::PermissionDeniedError(absl::StrCat("cannot write '", path, "'"));
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return absl::DataLossError(absl::StrCat("error writing '", path, "'"));
  return absl::OkStatus();
}

std::string JsonText(const nlohmann::ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

void WriteJsonLine(std::FILE* out, const nlohmann::ordered_json& j) {
  std::string s = JsonText(j);
  s.push_back('\n');
  std::fwrite(s.data(), 1, s.size(), out);
}

}  // namespace dpnav::cli
