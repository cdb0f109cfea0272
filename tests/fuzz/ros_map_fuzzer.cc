// Fuzz target: a ROS map_server map (YAML + PGM) through the in-memory loader
// the server uses (DecodeMap -> ParseRosMap). The input is split at the first
// kSeparator: the bytes before are the YAML, the bytes after the PGM (no
// separator: all YAML, empty PGM). unknown_is_free is the parity of the
// YAML's length, so every input byte stays part of the map text.
#include <cstddef>
#include <cstdint>
#include <variant>

#include "absl/strings/string_view.h"
#include "core/io/map_io.h"
#include "core/planning/map.h"
#include "tests/fuzz/fuzz_check.h"

namespace {
constexpr absl::string_view kSeparator = "\n%%PGM%%\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view input(reinterpret_cast<const char*>(data), size);
  absl::string_view yaml = input;
  absl::string_view pgm;
  if (const size_t at = input.find(kSeparator); at != absl::string_view::npos) {
    yaml = input.substr(0, at);
    pgm = input.substr(at + kSeparator.size());
  }
  dpnav::MapReadOptions options;
  options.unknown_is_free = (yaml.size() & 1) != 0;
  auto image_path = dpnav::RosYamlImagePath(yaml);
  auto grid = dpnav::ParseRosMap(yaml, pgm, options, "fuzz");
  auto decoded = dpnav::DecodeMap(dpnav::MapFormat::kRosYaml, yaml, pgm, options, "fuzz");
  FUZZ_CHECK(grid.ok() == decoded.ok());
  if (!grid.ok()) {
    FUZZ_CHECK(!grid.status().message().empty());
    return 0;
  }
  FUZZ_CHECK(image_path.ok());  // A map that parsed has an image key.
  FUZZ_CHECK(grid->width > 0 && grid->height > 0);
  FUZZ_CHECK(grid->blocked.size() == static_cast<size_t>(grid->width) * grid->height);
  for (uint8_t b : grid->blocked) FUZZ_CHECK(b == 0 || b == 1);
  FUZZ_CHECK(dpnav::ValidateMap(dpnav::Map(*grid)).ok());
  const auto* g = std::get_if<dpnav::OccupancyGrid>(&*decoded);
  FUZZ_CHECK(g != nullptr && g->blocked == grid->blocked);
  return 0;
}
