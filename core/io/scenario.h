// Scenario files: MovingAI `.scen` query lists and the `<scen>.optimal.csv`
// files of exact Euclidean optima that sit beside them in ../shared.
//
// `.scen`: an optional first line `version 1` (or `version 1.0`), then one
// query per line, fields split on any whitespace (tabs or spaces):
//   bucket map width height sx sy gx gy optimal
// Empty lines are skipped; every other malformed line is an INVALID_ARGUMENT
// naming its line number. For `.map` grids the coordinates are cell indices
// (QueryPoints turns them into cell centres); for `.json` and `.yaml` maps
// they are world coordinates.
//
// All functions are pure and thread-safe.
#ifndef DPNAV_CORE_IO_SCENARIO_H_
#define DPNAV_CORE_IO_SCENARIO_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/io/map_io.h"
#include "core/planning/geometry.h"

namespace dpnav {

// Largest scenario or optimal.csv file accepted.
inline constexpr size_t kMaxScenarioBytes = size_t{256} << 20;

struct ScenarioQuery {
  int bucket = 0;
  std::string map;  // The map file named on the line (informational).
  double map_width = 0;
  double map_height = 0;
  Vec2 start{0, 0};  // As written in the file (cell indices for .map).
  Vec2 goal{0, 0};
  double optimal = 0;  // The file's optimum (octile for MovingAI grids).
};

absl::StatusOr<std::vector<ScenarioQuery>> ParseScenario(absl::string_view text);
absl::StatusOr<std::vector<ScenarioQuery>> ReadScenarioFile(const std::string& path);

// One line of `<scen>.optimal.csv`: `sx,sy,gx,gy,euclidean_optimal`, the
// points already cell centres.
struct OptimalEntry {
  Vec2 start{0, 0};
  Vec2 goal{0, 0};
  double optimal = 0;
};

// The header line `sx,sy,gx,gy,euclidean_optimal` is required.
absl::StatusOr<std::vector<OptimalEntry>> ParseOptimalCsv(absl::string_view text);
absl::StatusOr<std::vector<OptimalEntry>> ReadOptimalCsv(const std::string& path);

// The query's start and goal in the map's world coordinates: cell centres
// (x + 0.5, y + 0.5) for MovingAI maps, the file's values otherwise.
std::pair<Vec2, Vec2> QueryPoints(MapFormat format, const ScenarioQuery& query);

}  // namespace dpnav

#endif  // DPNAV_CORE_IO_SCENARIO_H_
