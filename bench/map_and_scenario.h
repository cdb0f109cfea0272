// The bench tools' "MAP[:SCEN]" argument: a map file and its scenario (by
// default the map's path with .scen), read with core's readers; a message on
// stderr when either cannot be read. Plain functions: thread-safe.
#ifndef DPNAV_BENCH_MAP_AND_SCENARIO_H_
#define DPNAV_BENCH_MAP_AND_SCENARIO_H_

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/map.h"

namespace dpnav::bench {

struct MapAndScenario {
  Map map;
  std::vector<ScenarioQuery> queries;
};

inline std::optional<MapAndScenario> ReadMapAndScenario(const std::string& arg) {
  const size_t colon = arg.find(':');
  const std::string map_path = arg.substr(0, colon);
  const std::string scen_path = colon == std::string::npos
                                    ? map_path.substr(0, map_path.rfind('.')) + ".scen"
                                    : arg.substr(colon + 1);
  auto map = ReadMapFile(map_path);
  auto scen = ReadScenarioFile(scen_path);
  if (!map.ok() || !scen.ok()) {
    std::fprintf(stderr, "%s: cannot read the map or its scenario\n", arg.c_str());
    return std::nullopt;
  }
  return MapAndScenario{*std::move(map), *std::move(scen)};
}

}  // namespace dpnav::bench

#endif  // DPNAV_BENCH_MAP_AND_SCENARIO_H_
