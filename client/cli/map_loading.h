// Reading a map file and preparing it, as every local dpnav command does
// (plan-batch, paper-tables, render): one place for the steps and for the
// error a failed preparation reports. Thread-compatible (plain functions).
#ifndef DPNAV_CLIENT_CLI_MAP_LOADING_H_
#define DPNAV_CLIENT_CLI_MAP_LOADING_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "core/io/map_io.h"
#include "core/planning/map.h"
#include "core/planning/prepared_map.h"

namespace dpnav::cli {

struct LoadedMap {
  Map map;  // As read from the file (before inflation).
  std::shared_ptr<const PreparedMap> prepared;
};

// ReadMapFile(path, read) then PreparedMap::Create(map, prepare). Errors keep
// their code; a preparation error's message names the file ("preparing
// 'PATH': ...").
absl::StatusOr<LoadedMap> LoadPreparedMap(const std::string& path, const MapReadOptions& read = {},
                                          const PrepareOptions& prepare = {});

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_MAP_LOADING_H_
