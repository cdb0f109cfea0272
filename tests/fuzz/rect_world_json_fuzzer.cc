// Fuzz target: proto3 JSON of dpnav.v1.RectWorld -> ParseRectWorldJson, and
// DecodeMap (the server's path). A parsed world must validate and survive a
// round trip through RectWorldToJson unchanged.
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

#include "absl/strings/string_view.h"
#include "core/io/map_io.h"
#include "core/planning/map.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

bool SameBox(const dpnav::Box& a, const dpnav::Box& b) {
  return a.min.x() == b.min.x() && a.min.y() == b.min.y() && a.max.x() == b.max.x() &&
         a.max.y() == b.max.y();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view json(reinterpret_cast<const char*>(data), size);
  auto world = dpnav::ParseRectWorldJson(json);
  auto decoded = dpnav::DecodeMap(dpnav::MapFormat::kRectWorldJson, json, "", {}, "");
  FUZZ_CHECK(world.ok() == decoded.ok());
  if (!world.ok()) {
    FUZZ_CHECK(!world.status().message().empty());
    return 0;
  }
  FUZZ_CHECK(dpnav::ValidateMap(dpnav::Map(*world)).ok());
  FUZZ_CHECK(std::holds_alternative<dpnav::RectWorld>(*decoded));
  const std::string again = dpnav::RectWorldToJson(*world);
  auto reparsed = dpnav::ParseRectWorldJson(again);
  FUZZ_CHECK(reparsed.ok());
  FUZZ_CHECK(reparsed->name == world->name);
  FUZZ_CHECK(reparsed->width == world->width && reparsed->height == world->height);
  FUZZ_CHECK(reparsed->obstacles.size() == world->obstacles.size());
  for (size_t k = 0; k < world->obstacles.size(); ++k) {
    FUZZ_CHECK(SameBox(reparsed->obstacles[k], world->obstacles[k]));
  }
  return 0;
}
