// UpdateMap on the wire: the request checks done in the reactor, the core
// MapEdit a request stands for, and a live map's version in MapInfo.
//
// Limits: at most kMaxEditBoxes (1000) boxes per call (RESOURCE_EXHAUSTED);
// every coordinate finite and min < max on both axes, the time to live
// finite, >= 0 and at most kMaxUpdateTtl (30 days) (INVALID_ARGUMENT).
//
// Pure functions: thread-safe.
#ifndef DPNAV_SERVER_MAP_UPDATES_H_
#define DPNAV_SERVER_MAP_UPDATES_H_

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/planning/map_edit.h"
#include "dpnav/v1/dpnav.pb.h"
#include "server/map_version.h"

namespace dpnav::server {

inline constexpr absl::Duration kMaxUpdateTtl = absl::Hours(24 * 30);

// Map id, box count and values, time to live.
absl::Status CheckUpdateMap(const v1::UpdateMapRequest& request);
// The request's boxes (already checked).
MapEdit EditFromProto(const v1::UpdateMapRequest& request);
absl::Duration TtlFromProto(const v1::UpdateMapRequest& request);

// parent_id, base_id, version, blocked, cleared, expires_unix_ms.
void ToProtoVersion(const MapVersion& version, v1::MapInfo* info);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_MAP_UPDATES_H_
