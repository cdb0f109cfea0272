#include "core/render/render_png.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

extern char** environ;

namespace dpnav {
namespace {

absl::Status StopStatus(StopReason reason) {
  return reason == StopReason::kCancelled
             ? absl::CancelledError("cancelled while converting SVG to PNG")
             : absl::DeadlineExceededError("deadline exceeded while converting SVG to PNG");
}

// Removes a temporary folder and what is in it when it goes out of scope.
class TempFolder {
 public:
  TempFolder() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl =
        absl::StrCat(base != nullptr && *base != '\0' ? base : "/tmp", "/dpnav-png-XXXXXX");
    if (::mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  }
  ~TempFolder() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

absl::Status ConvertSvgFileToPng(const std::string& svg_path, const std::string& png_path,
                                 const StopCondition& stop) {
  if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
  // argv, not a shell: paths are passed through untouched.
  std::string format = "--format=png";
  std::string output = absl::StrCat("--output=", png_path);
  std::string program = kSvgToPngTool;
  std::string input = svg_path;
  std::string end_of_options = "--";
  std::vector<char*> argv = {program.data(),        format.data(), output.data(),
                             end_of_options.data(), input.data(),  nullptr};
  // The child reads nothing: stdin is /dev/null (a server's stdin may be
  // anything).
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc == ENOENT) {
    return absl::FailedPreconditionError(absl::StrCat(
        kSvgToPngTool, " not found on PATH: PNG output needs the Debian package librsvg2-bin"));
  }
  if (rc != 0) {
    return absl::InternalError(
        absl::StrCat("cannot start ", kSvgToPngTool, ": ", std::strerror(rc)));
  }
  int status = 0;
  // Poll (backing off to 5 ms) so that the child can be killed when the
  // deadline passes or the call is cancelled.
  absl::Duration nap = absl::Microseconds(200);
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) {
      return absl::InternalError(
          absl::StrCat("waiting for ", kSvgToPngTool, ": ", std::strerror(errno)));
    }
    if (StopReason why = stop.Check(); why != StopReason::kNone) {
      kill(pid, SIGKILL);
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      return StopStatus(why);
    }
    absl::SleepFor(nap);
    nap = std::min(nap * 2, absl::Milliseconds(5));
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

absl::StatusOr<std::string> SvgToPng(absl::string_view svg, const StopCondition& stop) {
  TempFolder dir;
  if (dir.path().empty()) {
    return absl::InternalError(
        absl::StrCat("cannot make a temporary folder for PNG conversion: ", std::strerror(errno)));
  }
  const std::string svg_path = dir.path() + "/picture.svg";
  const std::string png_path = dir.path() + "/picture.png";
  {
    std::ofstream out(svg_path, std::ios::binary | std::ios::trunc);
    out.write(svg.data(), static_cast<std::streamsize>(svg.size()));
    out.close();
    if (!out) return absl::InternalError(absl::StrCat("cannot write ", svg_path));
  }
  if (absl::Status s = ConvertSvgFileToPng(svg_path, png_path, stop); !s.ok()) return s;
  std::ifstream in(png_path, std::ios::binary);
  if (!in) return absl::InternalError(absl::StrCat(kSvgToPngTool, " wrote no ", png_path));
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return std::move(bytes).str();
}

}  // namespace dpnav
