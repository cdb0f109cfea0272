#include "client/cli/map_loading.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace dpnav::cli {

absl::StatusOr<LoadedMap> LoadPreparedMap(const std::string& path, const MapReadOptions& read,
                                          const PrepareOptions& prepare) {
  LoadedMap out;
  absl::StatusOr<Map> map = ReadMapFile(path, read);
  if (!map.ok()) return map.status();
  out.map = *std::move(map);
  auto prepared = PreparedMap::Create(out.map, prepare);
  if (!prepared.ok()) {
    return absl::Status(prepared.status().code(),
                        absl::StrCat("preparing '", path, "': ", prepared.status().message()));
  }
  out.prepared = *std::move(prepared);
  return out;
}

}  // namespace dpnav::cli
