// What makes a stored map a live map's version: its parent, the registered
// map at the root of its chain, its number, the changes applied to the
// parent and when it expires. A registered map has version 0 and no parent.
//
// Plain value: thread-compatible.
#ifndef DPNAV_SERVER_MAP_VERSION_H_
#define DPNAV_SERVER_MAP_VERSION_H_

#include <cstdint>
#include <string>

#include "core/planning/map_edit.h"

namespace dpnav::server {

struct MapVersion {
  std::string parent_id;        // Empty for a registered map.
  std::string base_id;          // Empty for a registered map.
  uint32_t number = 0;          // 0 for a registered map; the parent's + 1.
  MapEdit changes;              // Applied to the parent.
  int64_t expires_unix_ms = 0;  // 0: never.

  bool is_version() const { return number > 0; }
  bool ExpiredAt(int64_t unix_ms) const {
    return expires_unix_ms > 0 && unix_ms >= expires_unix_ms;
  }
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_MAP_VERSION_H_
