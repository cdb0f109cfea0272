// The registry: map id -> registered map, and the cache of prepared maps.
//
// Every registered map keeps its canonical (un-inflated) form in memory; the
// store, when there is one, is the durable copy and the source of truth that
// replicas share. Prepared maps (one per robot radius planned for) live in an
// LRU cache bounded by `cache_bytes`; an evicted one is prepared again from
// the canonical map on demand. The first request for a map that is not
// prepared prepares it; concurrent requests for the same map and radius wait
// for that one preparation instead of starting their own. A map this server
// does not hold but the store does is loaded on first use.
//
// Thread-safe. One absl::Mutex guards the index and the cache bookkeeping; it
// is never held while preparing, reading or writing files, or planning.
// Acquire() and Register() may block (on preparation or file I/O): call them
// from worker threads, never from an RPC reactor.
#ifndef DPNAV_SERVER_MAP_REGISTRY_H_
#define DPNAV_SERVER_MAP_REGISTRY_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "core/planning/map_edit.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "server/map_codec.h"
#include "server/map_store.h"
#include "server/map_version.h"

namespace dpnav::server {

struct MapSummary {
  std::string id;
  std::string name;
  std::string kind;  // "rect_world" or "grid".
  SourceKind source = SourceKind::kRectWorld;
  Box bounds;
  MapOptions options;
  PrepareStats stats;   // Of the registered radius (from the store until prepared here).
  bool cached = false;  // The registered radius is prepared in memory now.
  MapVersion version;   // A live map's version (UpdateMap); number 0 otherwise.
};

// What watchers hear about (server/map_watch.h).
struct MapEvent {
  enum class Kind { kNewVersion, kExpired, kDeleted };
  Kind kind = Kind::kNewVersion;
  MapSummary summary;  // The version (or map) the event is about.
};

struct RegistryStats {
  size_t registered_maps = 0;
  size_t prepared_maps = 0;  // Cache entries (map x radius).
  size_t cache_bytes = 0;
  size_t cache_limit_bytes = 0;
  uint64_t hits = 0;
  uint64_t misses = 0;
  uint64_t evictions = 0;
  uint64_t preparations = 0;
  // Wall time of the successful preparations, by part (PrepareStats).
  double inflate_seconds = 0;
  double raster_seconds = 0;
  double skeleton_seconds = 0;
  double corner_graph_seconds = 0;
  uint64_t preparation_failures = 0;
  uint64_t store_loads = 0;
  // Live maps: versions made here by UpdateMap, their preparation time, the
  // versions indexed now and those expired here.
  uint64_t updates = 0;
  double update_seconds = 0;
  size_t versions_held = 0;
  uint64_t expirations = 0;
};

class MapRegistry {
 public:
  struct Options {
    size_t cache_bytes = size_t{512} << 20;
    const MapStore* store = nullptr;  // Not owned; may be null (memory only).
    // Called (never under the registry's lock) for every version made or
    // expired and every map deleted through this registry. May be empty.
    std::function<void(const MapEvent&)> on_event;
    // The wall clock for expiries (tests pin it); empty: absl::Now().
    std::function<absl::Time()> now;
  };
  struct Registration {
    MapSummary summary;
    bool already_registered = false;
  };
  struct LoadReport {
    size_t loaded = 0;
    size_t skipped = 0;  // Torn or corrupt files (logged).
  };

  explicit MapRegistry(Options options);
  MapRegistry(const MapRegistry&) = delete;
  MapRegistry& operator=(const MapRegistry&) = delete;

  // Indexes every map file of the store (not prepared yet).
  LoadReport LoadStore();

  // Prepares the map (once, however many register it at the same time),
  // writes it to the store, then indexes it. A map already registered here
  // or in the store is answered with already_registered = true.
  absl::StatusOr<Registration> Register(const CanonicalMap& map);
  // NOT_FOUND when neither this server nor the store has it.
  absl::StatusOr<MapSummary> Get(absl::string_view id);
  // All maps, sorted by id; with a store, reconciled with its directory
  // (maps registered or deleted through other replicas).
  std::vector<MapSummary> List();
  // NOT_FOUND when neither this server nor the store had it.
  absl::Status Delete(absl::string_view id);

  // A new version of map `id`: `edit` applied to its canonical form
  // (core/planning/map_edit.h), prepared with its options, written to the
  // store, then indexed. Its id is the content hash, so an edit giving back a
  // map already held answers that map (already_registered). `ttl` > 0: the
  // version expires then. NOT_FOUND for unknown or expired ids;
  // INVALID_ARGUMENT / RESOURCE_EXHAUSTED for edits ApplyMapEdit refuses.
  absl::StatusOr<Registration> Update(absl::string_view id, const MapEdit& edit,
                                      absl::Duration ttl = absl::ZeroDuration());
  // Forgets every version whose expiry has passed (index and store) and
  // reports each through on_event. Returns how many expired.
  size_t ExpireDue();

  // The prepared map for planning with `robot_radius` (nullopt: the radius the
  // map was registered with), preparing it when not cached. `wait` bounds
  // waiting for a preparation that another request started
  // (DEADLINE_EXCEEDED / CANCELLED). NOT_FOUND for unknown ids.
  absl::StatusOr<std::shared_ptr<const PreparedMap>> Acquire(absl::string_view id,
                                                             std::optional<double> robot_radius,
                                                             const StopCondition& wait = {});

  const MapStore* store() const { return options_.store; }

  // Makes preparations in progress stop early (server shutdown).
  void Stop() { stopping_.store(true); }
  RegistryStats Stats() const;

 private:
  struct Prep {
    absl::Notification done;
    absl::StatusOr<std::shared_ptr<const PreparedMap>> result{absl::UnknownError("pending")};
  };
  struct PendingRegistration {
    absl::Notification done;
    absl::StatusOr<MapSummary> result{absl::UnknownError("pending")};
  };
  struct Entry;
  struct LruKey {
    Entry* entry;
    uint64_t radius_key;
  };
  struct Slot {
    std::shared_ptr<const PreparedMap> prepared;
    std::shared_ptr<Prep> inflight;
    size_t bytes = 0;
    std::list<LruKey>::iterator lru;
  };
  struct Entry {
    std::string id;
    SourceKind source = SourceKind::kRectWorld;
    MapOptions options;
    std::shared_ptr<const Map> map;
    PrepareStats stats;
    MapVersion version;
    absl::flat_hash_map<uint64_t, Slot> slots;
  };

  static uint64_t RadiusKey(double radius);
  StopCondition PrepareStop() const;

  absl::StatusOr<std::shared_ptr<Entry>> FindOrLoad(absl::string_view id,
                                                    const StopCondition& wait);
  // `parent`, when given, is the parent version's preparation at the map's
  // radius: the version is prepared from it (PreparedMap::CreateVersion with
  // version.changes), not from scratch.
  absl::StatusOr<Registration> RegisterVersion(const CanonicalMap& map, const MapVersion& version,
                                               std::shared_ptr<const PreparedMap> parent = nullptr);
  absl::StatusOr<MapSummary> DoRegister(const CanonicalMap& map, const MapVersion& version,
                                        const PreparedMap* parent, bool* already);
  absl::Time Now() const { return options_.now ? options_.now() : absl::Now(); }
  // Erases `entry` when it expired by `now`; true when it did (the event is
  // appended to `events`, the store file removed).
  bool ExpireIfDue(const std::shared_ptr<Entry>& entry, std::vector<MapEvent>* events);
  void Emit(const std::vector<MapEvent>& events) const;
  std::shared_ptr<Entry> EntryFromStored(StoredMap stored);
  // Inserts `entry` unless the id is indexed; returns the indexed one.
  std::shared_ptr<Entry> IndexLocked(std::shared_ptr<Entry> entry)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void AdmitLocked(Entry* entry, uint64_t key, std::shared_ptr<const PreparedMap> prepared)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void EvictLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void EraseLocked(absl::string_view id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  MapSummary SummaryLocked(const Entry& entry) const ABSL_SHARED_LOCKS_REQUIRED(mu_);

  const Options options_;
  std::atomic<bool> stopping_{false};

  mutable absl::Mutex mu_;
  absl::flat_hash_map<std::string, std::shared_ptr<Entry>> index_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_map<std::string, std::shared_ptr<PendingRegistration>> pending_
      ABSL_GUARDED_BY(mu_);
  std::list<LruKey> lru_ ABSL_GUARDED_BY(mu_);  // Front: most recently used.
  size_t cache_bytes_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t hits_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t misses_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t evictions_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t preparations_ ABSL_GUARDED_BY(mu_) = 0;
  PrepareStats prepared_time_ ABSL_GUARDED_BY(mu_);  // Sums of the *_ms parts.
  void CountPreparationLocked(const PrepareStats& s) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  uint64_t preparation_failures_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t store_loads_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t updates_ ABSL_GUARDED_BY(mu_) = 0;
  double update_seconds_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t expirations_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_MAP_REGISTRY_H_
