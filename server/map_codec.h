// Maps on the wire and at rest: dpnav.v1.Map -> core Map (every format:
// rectangle world, raw grid, encoded MovingAI / ROS YAML+PGM / JSON through
// core/map_io.h), the canonical form, its byte encoding and the map id.
//
// The canonical form makes equal maps equal values: rectangle obstacles sorted
// and de-duplicated, grid cells folded to 0/1, -0 folded into +0. The map id
// is "m_" + the first 128 bits (hex) of SHA-256 over a version tag, the
// canonical bytes and the preparation options that change the prepared map
// (robot radius; raster resolution for rectangle worlds). The name is a label
// and not part of the id. Ids are therefore the same on every replica, across
// restarts and for the same map sent in different formats.
//
// Pure functions: thread-safe.
#ifndef DPNAV_SERVER_MAP_CODEC_H_
#define DPNAV_SERVER_MAP_CODEC_H_

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/map.h"
#include "core/planning/prepared_map.h"
#include "dpnav/v1/dpnav.pb.h"

namespace dpnav::server {

// Preparation options as registered (dpnav.v1.PrepareOptions, validated).
struct MapOptions {
  double robot_radius = 0;
  double raster_resolution = 0;  // 0 = core's default; ignored for grids.
  bool unknown_is_free = false;  // Only affects decoding ROS maps.
};

// What a map was registered from: tells a client which way its axes point
// (dpnav.v1.MapKind). A label like the name: not part of the id, so the first
// registration of a map decides it.
enum class SourceKind : uint8_t {
  kRectWorld = 1,      // RectWorld message or rectangle-world JSON.
  kOccupancyGrid = 2,  // Raw OccupancyGrid message.
  kMovingAi = 3,       // MovingAI `.map` (y = file row, down the file).
  kRos = 4,            // ROS YAML + PGM (first image row = highest y).
};

// The kind a map has when nothing says more: kRectWorld or kOccupancyGrid.
SourceKind DefaultSourceKind(const Map& map);
// False for values that are not a SourceKind or do not fit the map's type.
bool SourceKindFits(uint8_t kind, const Map& map);
v1::MapKind ToProtoMapKind(SourceKind kind);

// What a registration decodes to.
struct CanonicalMap {
  std::string id;
  SourceKind source = SourceKind::kRectWorld;
  MapOptions options;
  std::shared_ptr<const Map> map;  // Canonical, not inflated; its name set.
  std::string canonical_bytes;     // EncodeCanonicalMap(*map).
};

struct MapLimits {
  // Largest grid, and largest raster a rectangle world may ask for.
  int64_t max_cells = kMaxRasterCells;
};

// Validates and decodes a registration. INVALID_ARGUMENT for malformed input
// (no map kind, NaN sizes, cell count not width x height, bad encoded bytes);
// RESOURCE_EXHAUSTED for input over a limit (cells, obstacles, bytes).
absl::StatusOr<CanonicalMap> DecodeRegistration(const v1::Map& map,
                                                const v1::PrepareOptions& options,
                                                const MapLimits& limits);

absl::StatusOr<MapOptions> DecodeOptions(const v1::PrepareOptions& options);
void EncodeOptions(const MapOptions& options, v1::PrepareOptions* out);

// Sorts and de-duplicates obstacles, folds cells to 0/1 and -0 to +0.
void Canonicalize(Map* map);

// The canonical byte encoding (without the name) and its inverse.
std::string EncodeCanonicalMap(const Map& canonical);
absl::StatusOr<Map> DecodeCanonicalMap(absl::string_view bytes, std::string name);

// The id of a canonical map prepared with `options` (raster_resolution must
// already be 0 for grids, as DecodeRegistration leaves it).
std::string ComputeMapId(absl::string_view canonical_bytes, const MapOptions& options);
// "m_" followed by 32 lowercase hex digits.
bool IsWellFormedMapId(absl::string_view id);

// "rect_world" or "grid" (MapInfo.kind, deprecated for map_kind).
absl::string_view MapKindName(const Map& map);

// Core preparation options for the map registered with `options`, planned
// for `robot_radius`.
PrepareOptions ToPrepareOptions(const MapOptions& options, double robot_radius);

// Hex SHA-256 of `bytes` (64 digits).
std::string Sha256Hex(absl::string_view bytes);
// Raw SHA-256 of `bytes` (32 bytes).
std::string Sha256(absl::string_view bytes);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_MAP_CODEC_H_
