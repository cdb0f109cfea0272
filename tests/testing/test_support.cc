#include "testing/test_support.h"

#include <cstdlib>
#include <filesystem>

namespace dpnav::testing {

std::string SourcePath(const std::string& rel) { return std::string(DPNAV_SOURCE_DIR) + "/" + rel; }
std::string BinaryPath(const std::string& rel) { return std::string(DPNAV_BINARY_DIR) + "/" + rel; }

std::optional<std::string> SharedDir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("DPNAV_SHARED_DIR"); env && *env) {
    if (fs::is_directory(env)) return fs::absolute(env).string();
    return std::nullopt;
  }
  fs::path p = fs::path(DPNAV_SOURCE_DIR).parent_path() / "shared";
  if (fs::is_directory(p / "maps")) return fs::canonical(p).string();
  return std::nullopt;
}

}  // namespace dpnav::testing
