// Fuzz target: MovingAI `.map` text -> ParseMovingAiMap, and the same bytes
// through DecodeMap (the server's path). A parsed grid must be consistent:
// positive sizes, width * height cells of 0/1, and DecodeMap must agree.
#include <cstddef>
#include <cstdint>
#include <variant>

#include "absl/strings/string_view.h"
#include "core/io/map_io.h"
#include "core/planning/map.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view text(reinterpret_cast<const char*>(data), size);
  auto grid = dpnav::ParseMovingAiMap(text, "fuzz");
  auto decoded = dpnav::DecodeMap(dpnav::MapFormat::kMovingAi, text, "", {}, "fuzz");
  FUZZ_CHECK(grid.ok() == decoded.ok());
  if (!grid.ok()) {
    FUZZ_CHECK(!grid.status().message().empty());
    return 0;
  }
  FUZZ_CHECK(grid->width > 0 && grid->height > 0);
  FUZZ_CHECK(grid->blocked.size() == static_cast<size_t>(grid->width) * grid->height);
  for (uint8_t b : grid->blocked) FUZZ_CHECK(b == 0 || b == 1);
  FUZZ_CHECK(dpnav::ValidateMap(dpnav::Map(*grid)).ok());
  const auto* g = std::get_if<dpnav::OccupancyGrid>(&*decoded);
  FUZZ_CHECK(g != nullptr);
  FUZZ_CHECK(g->width == grid->width && g->height == grid->height);
  FUZZ_CHECK(g->blocked == grid->blocked);
  return 0;
}
