#include "core/internal/render_png.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "absl/strings/str_cat.h"

extern char** environ;

namespace dpnav::internal {

absl::Status ConvertSvgFileToPng(const std::string& svg_path, const std::string& png_path) {
  // argv, not a shell: paths are passed through untouched.
  std::string format = "--format=png";
  std::string output = absl::StrCat("--output=", png_path);
  std::string program = kSvgToPngTool;
  std::string input = svg_path;
  std::string end_of_options = "--";
  std::vector<char*> argv = {program.data(),        format.data(), output.data(),
                             end_of_options.data(), input.data(),  nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc == ENOENT) {
    return absl::FailedPreconditionError(absl::StrCat(
        kSvgToPngTool, " not found on PATH: PNG output needs the Debian package librsvg2-bin"));
  }
  if (rc != 0) {
    return absl::InternalError(
        absl::StrCat("cannot start ", kSvgToPngTool, ": ", std::strerror(rc)));
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      return absl::InternalError(
          absl::StrCat("waiting for ", kSvgToPngTool, ": ", std::strerror(errno)));
    }
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return absl::OkStatus();
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    return absl::FailedPreconditionError(
        absl::StrCat(kSvgToPngTool, " could not be run: install librsvg2-bin"));
  }
  return absl::InternalError(
      absl::StrCat(kSvgToPngTool, " failed converting ", svg_path, " to ", png_path, " (",
                   WIFEXITED(status) ? absl::StrCat("exit status ", WEXITSTATUS(status))
                                     : absl::StrCat("signal ", WTERMSIG(status)),
                   ")"));
}

}  // namespace dpnav::internal
