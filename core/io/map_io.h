// Map readers: rectangle-world JSON (the proto3 JSON form of dpnav.v1.RectWorld),
// MovingAI `.map` grids and ROS map_server maps (YAML + PGM), from files or
// from bytes already in memory (the server's EncodedMap).
//
// Every reader checks sizes before it allocates from them, caps its input
// (kMaxMapInputBytes), and returns a validated Map (ValidateMap) or a clear
// error: INVALID_ARGUMENT for malformed input, RESOURCE_EXHAUSTED for input
// over a limit, NOT_FOUND / PERMISSION_DENIED for files that cannot be read.
//
// Conventions (see core/map.h):
// - MovingAI: origin (0, 0), resolution 1, grid row j = file row j (y down),
//   so world coordinates are the file's cell coordinates.
// - ROS: origin and resolution from the YAML; the origin is the image's
//   lower-left corner and y points up, so grid row j = image row (H - 1 - j).
//   Cells are read as map_server does: p = (maxval - v) / maxval (`negate`
//   flips it to v / maxval); see ParseRosMap for the modes.
//
// All functions are pure (no shared state) and thread-safe.
#ifndef DPNAV_CORE_IO_MAP_IO_H_
#define DPNAV_CORE_IO_MAP_IO_H_

#include <cstddef>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/map.h"

namespace dpnav {

// Largest map input accepted (a file, or the bytes of an EncodedMap field).
inline constexpr size_t kMaxMapInputBytes = size_t{256} << 20;  // 256 MiB.
// Largest rectangle-world JSON (100k obstacles pretty-printed is ~12 MB).
inline constexpr size_t kMaxRectWorldJsonBytes = size_t{64} << 20;
// Largest ROS YAML (a real one is a few hundred bytes).
inline constexpr size_t kMaxRosYamlBytes = size_t{1} << 20;

struct MapReadOptions {
  // ROS maps: cells that are neither free nor occupied (trinary "unknown")
  // count as free instead of blocked.
  bool unknown_is_free = false;
  // ReadMapFile on a ROS YAML: by default the `image` path must be relative
  // and stay inside the YAML's folder (no absolute path, no escaping '..'),
  // so a YAML cannot make a reader open an arbitrary file. Set for trusted
  // local files whose image lives elsewhere.
  bool allow_any_image_path = false;
  // Largest grid accepted (at most kMaxGridCells). Checked against the size
  // a MovingAI header or PGM header declares, before the body is read, so a
  // reader with a tighter limit (the server's --max-map-cells) refuses an
  // oversized map without parsing it.
  int64_t max_cells = kMaxGridCells;
};

enum class MapFormat {
  kRectWorldJson,  // `.json`
  kMovingAi,       // `.map`
  kRosYaml,        // `.yaml` / `.yml` (+ the PGM it names)
};

// "rect_world_json", "movingai", "ros_yaml".
absl::string_view MapFormatName(MapFormat format);
// By the path's extension (case-insensitive): .json, .map, .yaml/.yml.
absl::StatusOr<MapFormat> MapFormatFromPath(absl::string_view path);

// The proto3 JSON form of dpnav.v1.RectWorld:
// {"name", "width", "height", "obstacles": [{"min_x", "min_y", "max_x", "max_y"}]}.
// Unknown fields are rejected (they are most likely typos).
absl::StatusOr<RectWorld> ParseRectWorldJson(absl::string_view json);
// The same proto3 JSON form, written with full double precision.
std::string RectWorldToJson(const RectWorld& world);

// A MovingAI `.map`: `type octile`, `height H`, `width W` (either order),
// `map`, then H rows of W characters; `.` `G` `S` are passable, every other
// character blocked. CRLF line ends are accepted; short, long or missing rows
// and extra non-empty lines are errors.
absl::StatusOr<OccupancyGrid> ParseMovingAiMap(absl::string_view text, std::string name,
                                               int64_t max_cells = kMaxGridCells);

// A ROS map_server map: the YAML text and the bytes of the PGM it names (the
// YAML's `image` key is required but not opened here). Keys: image,
// resolution (> 0), origin [x, y, yaw] (yaw must be 0: grids are axis-aligned),
// negate (0/1 or bool, default 0), occupied_thresh (default 0.65), free_thresh
// (default 0.196), mode (default trinary). PGM: P5 or P2, maxval 1..65535.
// Modes, with p as above:
// - trinary: occupied when p > occupied_thresh, free when p < free_thresh,
//   unknown otherwise.
// - scale: as trinary, but what map_server writes as a graded occupancy
//   (between the thresholds) counts as blocked: only p < free_thresh is free.
// - raw: the pixel value itself is the occupancy: 0 free, 1..100 occupied,
//   anything above 100 unknown (255 is map_server's -1).
// Unknown cells are blocked unless options.unknown_is_free.
absl::StatusOr<OccupancyGrid> ParseRosMap(absl::string_view yaml, absl::string_view pgm_bytes,
                                          const MapReadOptions& options, std::string name);

// The `image` value of a ROS YAML (INVALID_ARGUMENT when it is missing).
absl::StatusOr<std::string> RosYamlImagePath(absl::string_view yaml);

// Encoded map bytes as the server receives them (EncodedMap): `data` is the
// JSON, the .map text or the YAML; `image` the PGM bytes (ROS only; must be
// empty otherwise). Nothing is read from disk. For JSON a non-empty `name`
// replaces the name inside the file.
absl::StatusOr<Map> DecodeMap(MapFormat format, absl::string_view data, absl::string_view image,
                              const MapReadOptions& options, std::string name);

// Reads a map file by its extension; the map's name is the file's stem. A ROS
// YAML's image is read relative to the YAML's folder (see MapReadOptions).
absl::StatusOr<Map> ReadMapFile(const std::string& path, const MapReadOptions& options = {});

// Reads a whole file, refusing files larger than `max_bytes`
// (RESOURCE_EXHAUSTED) before reading them.
absl::StatusOr<std::string> ReadFileWithLimit(const std::string& path,
                                              size_t max_bytes = kMaxMapInputBytes);

}  // namespace dpnav

#endif  // DPNAV_CORE_IO_MAP_IO_H_
