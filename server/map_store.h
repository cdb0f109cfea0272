// The map store (`--map-store DIR`): each registered map is one file
// DIR/<map id>.dpmap holding a header (magic, version, flags, payload
// length, SHA-256 of the payload) and the payload (id, name, options,
// preparation figures, registration time, canonical map bytes and, with
// flag 1, the map's source kind and preparation parts; with flag 2, a live
// map's version: parent, base, number, expiry and changes). A file is written to a temporary name,
// fsynced, renamed into place and the directory fsynced, so a map whose
// RegisterMap returned OK survives kill -9 and power loss, and readers never
// see a half-written file under its final name. Every byte of a file is
// covered: the payload by the checksum, each header field by a check of its
// own (unknown flags are refused), so a torn or corrupted file is reported
// as DATA_LOSS.
//
// Several processes may share one directory (replicas): every operation is a
// single atomic file-system step, so MapStore keeps no state beyond the path
// and is thread-safe.
#ifndef DPNAV_SERVER_MAP_STORE_H_
#define DPNAV_SERVER_MAP_STORE_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/planning/map.h"
#include "core/planning/prepared_map.h"
#include "server/map_codec.h"
#include "server/map_version.h"

namespace dpnav::server {

struct StoredMap {
  std::string id;
  SourceKind source = SourceKind::kRectWorld;
  MapOptions options;
  std::shared_ptr<const Map> map;  // Canonical, not inflated; name inside.
  PrepareStats stats;              // Figures from the registering server.
  int64_t registered_unix_ms = 0;
  MapVersion version;  // A live map's version (flag 2); number 0 otherwise.
};

class MapStore {
 public:
  // Creates `dir` when missing. Removes temporary files left by crashed
  // writers (older than ten minutes, so a live replica's are kept).
  static absl::StatusOr<std::unique_ptr<MapStore>> Open(const std::string& dir);

  // Writes (or atomically replaces) the map's file; durable when OK.
  absl::Status Put(const StoredMap& map) const;
  // NOT_FOUND when absent, DATA_LOSS when torn, corrupt or inconsistent.
  absl::StatusOr<StoredMap> Get(absl::string_view id) const;
  bool Contains(absl::string_view id) const;
  // NOT_FOUND when absent.
  absl::Status Remove(absl::string_view id) const;
  // The ids of all map files (not checked for integrity), sorted.
  std::vector<std::string> ListIds() const;

  const std::string& dir() const { return dir_; }
  std::string PathOf(absl::string_view id) const;

  // The file format, exposed for tests.
  static std::string EncodeFile(const StoredMap& map);
  static absl::StatusOr<StoredMap> DecodeFile(absl::string_view bytes);

 private:
  explicit MapStore(std::string dir) : dir_(std::move(dir)) {}
  std::string dir_;
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_MAP_STORE_H_
