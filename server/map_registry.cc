#include "server/map_registry.h"

#include <algorithm>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "server/untrusted_text.h"
#include "spdlog/spdlog.h"

namespace dpnav::server {
namespace {

// The corner graph included once built (PrepareStats::bytes_held).
size_t PreparedBytes(const PreparedMap& p) { return p.stats().bytes_held; }

// Builds, before the map is cached, the visibility graph dp_plus (the default
// planner) refines with, so its one-off cost (up to ~0.7 s on a 256x256 city
// grid) lands on the preparation, not on the first PlanPath's deadline, and
// the cache accounts for its bytes from the start. Bound to the preparation's
// stop (shutdown): a stopped build is simply made again by the first query.
void WarmForPlanning(const PreparedMap& p, const StopCondition& stop) {
  (void)p.refinement_visibility(stop);
}

// Waits for `done`, giving up when `stop` fires.
absl::Status Await(const absl::Notification& done, const StopCondition& stop) {
  while (!done.WaitForNotificationWithTimeout(absl::Milliseconds(5))) {
    switch (stop.Check()) {
      case StopReason::kCancelled:
        return absl::CancelledError("cancelled while waiting for the map's preparation");
      case StopReason::kDeadlineExceeded:
        return absl::DeadlineExceededError(
            "deadline exceeded while waiting for the map's preparation");
      case StopReason::kNone:
        break;
    }
  }
  return absl::OkStatus();
}

absl::Status NotFound(absl::string_view id) {
  return absl::NotFoundError(absl::StrCat("no map with id '", id, "'"));
}

}  // namespace

MapRegistry::MapRegistry(Options options) : options_(options) {}

uint64_t MapRegistry::RadiusKey(double radius) {
  if (radius == 0) radius = 0;  // Fold -0.
  uint64_t bits;
  std::memcpy(&bits, &radius, sizeof bits);
  return bits;
}

StopCondition MapRegistry::PrepareStop() const {
  // A preparation serves every request waiting for it, so only shutdown
  // stops it, not the deadline of the request that started it.
  return StopCondition(absl::InfiniteFuture(), [this] { return stopping_.load(); });
}

std::shared_ptr<MapRegistry::Entry> MapRegistry::EntryFromStored(StoredMap stored) {
  auto entry = std::make_shared<Entry>();
  entry->id = std::move(stored.id);
  entry->source = stored.source;
  entry->options = stored.options;
  entry->map = std::move(stored.map);
  entry->stats = stored.stats;
  entry->version = std::move(stored.version);
  return entry;
}

std::shared_ptr<MapRegistry::Entry> MapRegistry::IndexLocked(std::shared_ptr<Entry> entry) {
  auto [it, inserted] = index_.try_emplace(entry->id, entry);
  return it->second;
}

MapRegistry::LoadReport MapRegistry::LoadStore() {
  LoadReport report;
  if (options_.store == nullptr) return report;
  for (const std::string& id : options_.store->ListIds()) {
    auto stored = options_.store->Get(id);
    if (!stored.ok()) {
      spdlog::error("map store: skipping {}: {}", id, EscapeUntrusted(stored.status().message()));
      ++report.skipped;
      continue;
    }
    auto entry = EntryFromStored(*std::move(stored));
    absl::MutexLock lock(&mu_);
    IndexLocked(std::move(entry));
    ++store_loads_;
    ++report.loaded;
  }
  return report;
}

absl::StatusOr<std::shared_ptr<MapRegistry::Entry>> MapRegistry::FindOrLoad(
    absl::string_view id, const StopCondition& wait) {
  for (;;) {
    std::shared_ptr<PendingRegistration> pending;
    std::shared_ptr<Entry> found;
    {
      absl::MutexLock lock(&mu_);
      if (auto it = index_.find(id); it != index_.end()) found = it->second;
      if (auto it = pending_.find(id); it != pending_.end()) pending = it->second;
    }
    if (found) {
      std::vector<MapEvent> events;
      if (!ExpireIfDue(found, &events)) return found;
      Emit(events);
      return absl::NotFoundError(absl::StrCat("map version '", id, "' expired"));
    }
    if (pending) {
      // Registered on this server right now: wait for it, then look again.
      if (absl::Status s = Await(pending->done, wait); !s.ok()) return s;
      if (!pending->result.ok()) return NotFound(id);
      continue;
    }
    if (options_.store == nullptr) return NotFound(id);
    auto stored = options_.store->Get(id);
    if (!stored.ok()) {
      if (!absl::IsNotFound(stored.status())) {
        spdlog::error("map store: cannot load {}: {}", std::string(id),
                      EscapeUntrusted(stored.status().message()));
      }
      return NotFound(id);
    }
    auto entry = EntryFromStored(*std::move(stored));
    if (entry->version.ExpiredAt(absl::ToUnixMillis(Now()))) {
      // Expired while no replica was looking: the first to see it removes it.
      std::vector<MapEvent> events;
      ExpireIfDue(entry, &events);
      Emit(events);
      return absl::NotFoundError(absl::StrCat("map version '", id, "' expired"));
    }
    absl::MutexLock lock(&mu_);
    ++store_loads_;
    return IndexLocked(std::move(entry));
  }
}

bool MapRegistry::ExpireIfDue(const std::shared_ptr<Entry>& entry, std::vector<MapEvent>* events) {
  if (!entry->version.ExpiredAt(absl::ToUnixMillis(Now()))) return false;
  MapEvent event;
  event.kind = MapEvent::Kind::kExpired;
  {
    absl::MutexLock lock(&mu_);
    event.summary = SummaryLocked(*entry);
    auto it = index_.find(entry->id);
    if (it != index_.end() && it->second == entry) {
      EraseLocked(entry->id);
      ++expirations_;
    }
  }
  if (options_.store != nullptr) {
    absl::Status s = options_.store->Remove(entry->id);
    if (!s.ok() && !absl::IsNotFound(s)) {
      spdlog::error("map store: cannot remove expired {}: {}", entry->id,
                    EscapeUntrusted(s.message()));
    }
  }
  spdlog::info("map version {} expired", entry->id);
  events->push_back(std::move(event));
  return true;
}

void MapRegistry::Emit(const std::vector<MapEvent>& events) const {
  if (!options_.on_event) return;
  for (const MapEvent& e : events) options_.on_event(e);
}

size_t MapRegistry::ExpireDue() {
  const int64_t now = absl::ToUnixMillis(Now());
  std::vector<std::shared_ptr<Entry>> due;
  {
    absl::MutexLock lock(&mu_);
    for (const auto& [id, entry] : index_) {
      if (entry->version.ExpiredAt(now)) due.push_back(entry);
    }
  }
  std::vector<MapEvent> events;
  for (const auto& entry : due) ExpireIfDue(entry, &events);
  Emit(events);
  return events.size();
}

absl::StatusOr<MapRegistry::Registration> MapRegistry::Update(absl::string_view id,
                                                              const MapEdit& edit,
                                                              absl::Duration ttl) {
  auto found = FindOrLoad(id, StopCondition());
  if (!found.ok()) return found.status();
  const std::shared_ptr<Entry> parent = *std::move(found);
  const absl::Time start = absl::Now();
  auto edited = ApplyMapEdit(*parent->map, edit);
  if (!edited.ok()) return edited.status();
  Canonicalize(&*edited);
  CanonicalMap map;
  map.source = parent->source;
  map.options = parent->options;
  map.map = std::make_shared<const Map>(*std::move(edited));
  map.canonical_bytes = EncodeCanonicalMap(*map.map);
  map.id = ComputeMapId(map.canonical_bytes, map.options);
  MapVersion version;
  version.parent_id = parent->id;
  version.base_id = parent->version.is_version() ? parent->version.base_id : parent->id;
  version.number = parent->version.number + 1;
  version.changes = edit;
  if (ttl > absl::ZeroDuration()) {
    version.expires_unix_ms = std::max<int64_t>(1, absl::ToUnixMillis(Now() + ttl));
  }
  // The parent's preparation at the map's radius, when cached: the version
  // is derived from it.
  std::shared_ptr<const PreparedMap> parent_prepared;
  {
    absl::MutexLock lock(&mu_);
    auto it = parent->slots.find(RadiusKey(parent->options.robot_radius));
    if (it != parent->slots.end()) parent_prepared = it->second.prepared;
  }
  auto registered = RegisterVersion(map, version, std::move(parent_prepared));
  if (registered.ok() && !registered->already_registered) {
    absl::MutexLock lock(&mu_);
    ++updates_;
    update_seconds_ += absl::ToDoubleSeconds(absl::Now() - start);
  }
  return registered;
}

absl::StatusOr<std::shared_ptr<const PreparedMap>> MapRegistry::Acquire(
    absl::string_view id, std::optional<double> robot_radius, const StopCondition& wait) {
  auto found = FindOrLoad(id, wait);
  if (!found.ok()) return found.status();
  std::shared_ptr<Entry> entry = *std::move(found);
  const double radius = robot_radius.value_or(entry->options.robot_radius);
  if (!std::isfinite(radius) || radius < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot radius must be finite and >= 0 (got ", radius, ")"));
  }
  const uint64_t key = RadiusKey(radius);
  std::shared_ptr<Prep> prep;
  bool mine = false;
  {
    absl::MutexLock lock(&mu_);
    Slot& slot = entry->slots[key];
    if (slot.prepared) {
      ++hits_;
      lru_.splice(lru_.begin(), lru_, slot.lru);
      // The lazily built visibility graph grows a prepared map.
      const size_t bytes = PreparedBytes(*slot.prepared);
      cache_bytes_ += bytes - slot.bytes;
      slot.bytes = bytes;
      return slot.prepared;
    }
    if (!slot.inflight) {
      slot.inflight = std::make_shared<Prep>();
      mine = true;
      ++misses_;
    }
    prep = slot.inflight;
  }
  if (!mine) {
    if (absl::Status s = Await(prep->done, wait); !s.ok()) return s;
    return prep->result;
  }
  auto result =
      PreparedMap::Create(*entry->map, ToPrepareOptions(entry->options, radius), PrepareStop());
  if (result.ok()) WarmForPlanning(**result, PrepareStop());
  {
    absl::MutexLock lock(&mu_);
    Slot& slot = entry->slots[key];
    slot.inflight.reset();
    if (result.ok()) {
      ++preparations_;
      CountPreparationLocked((*result)->stats());
      auto it = index_.find(entry->id);
      // A map deleted meanwhile is planned on this once but not cached.
      if (it != index_.end() && it->second == entry) {
        if (radius == entry->options.robot_radius) entry->stats = (*result)->stats();
        AdmitLocked(entry.get(), key, *result);
      }
    } else {
      ++preparation_failures_;
      spdlog::warn("preparing map {} (radius {}) failed: {}", entry->id, radius,
                   EscapeUntrusted(result.status().ToString()));
    }
  }
  prep->result = result;
  prep->done.Notify();
  return result;
}

void MapRegistry::AdmitLocked(Entry* entry, uint64_t key,
                              std::shared_ptr<const PreparedMap> prepared) {
  Slot& slot = entry->slots[key];
  if (slot.prepared) return;
  slot.bytes = PreparedBytes(*prepared);
  slot.prepared = std::move(prepared);
  lru_.push_front(LruKey{entry, key});
  slot.lru = lru_.begin();
  cache_bytes_ += slot.bytes;
  EvictLocked();
}

void MapRegistry::EvictLocked() {
  // The most recent entry stays even when it alone is over the limit: the
  // request that prepared it is about to plan on it.
  while (cache_bytes_ > options_.cache_bytes && lru_.size() > 1) {
    const LruKey victim = lru_.back();
    lru_.pop_back();
    Slot& slot = victim.entry->slots[victim.radius_key];
    cache_bytes_ -= slot.bytes;
    slot.bytes = 0;
    slot.prepared.reset();  // Requests planning on it keep their reference.
    ++evictions_;
  }
}

void MapRegistry::EraseLocked(absl::string_view id) {
  auto it = index_.find(id);
  if (it == index_.end()) return;
  for (auto& [key, slot] : it->second->slots) {
    if (slot.prepared) {
      lru_.erase(slot.lru);
      cache_bytes_ -= slot.bytes;
      slot.prepared.reset();
    }
  }
  index_.erase(it);
}

void MapRegistry::CountPreparationLocked(const PrepareStats& s) {
  prepared_time_.inflate_ms += s.inflate_ms;
  prepared_time_.raster_ms += s.raster_ms;
  prepared_time_.skeleton_ms += s.skeleton_ms;
  prepared_time_.corner_graph_ms += s.corner_graph_ms;
}

MapSummary MapRegistry::SummaryLocked(const Entry& entry) const {
  MapSummary s;
  s.id = entry.id;
  s.name = MapName(*entry.map);
  s.kind = std::string(MapKindName(*entry.map));
  s.source = entry.source;
  s.bounds = MapBounds(*entry.map);
  s.options = entry.options;
  s.stats = entry.stats;
  s.version = entry.version;
  auto it = entry.slots.find(RadiusKey(entry.options.robot_radius));
  s.cached = it != entry.slots.end() && it->second.prepared != nullptr;
  return s;
}

absl::StatusOr<MapSummary> MapRegistry::DoRegister(const CanonicalMap& map,
                                                   const MapVersion& version,
                                                   const PreparedMap* parent, bool* already) {
  const MapStore* store = options_.store;
  if (store != nullptr && store->Contains(map.id)) {
    // Registered through another replica (or before a restart).
    auto stored = store->Get(map.id);
    if (stored.ok()) {
      *already = true;
      auto entry = EntryFromStored(*std::move(stored));
      absl::MutexLock lock(&mu_);
      ++store_loads_;
      return SummaryLocked(*IndexLocked(std::move(entry)));
    }
    spdlog::error("map store: replacing unreadable {}: {}", map.id,
                  EscapeUntrusted(stored.status().message()));
  }
  auto prepared =
      parent != nullptr
          ? PreparedMap::CreateVersion(*parent, *map.map, version.changes, PrepareStop())
          : PreparedMap::Create(*map.map, ToPrepareOptions(map.options, map.options.robot_radius),
                                PrepareStop());
  if (!prepared.ok()) {
    absl::MutexLock lock(&mu_);
    ++preparation_failures_;
    return prepared.status();
  }
  WarmForPlanning(**prepared, PrepareStop());
  StoredMap stored;
  stored.id = map.id;
  stored.source = map.source;
  stored.options = map.options;
  stored.map = map.map;
  stored.stats = (*prepared)->stats();
  stored.registered_unix_ms = absl::ToUnixMillis(absl::Now());
  stored.version = version;
  if (store != nullptr) {
    // Durable before the caller hears OK.
    if (absl::Status s = store->Put(stored); !s.ok()) return s;
  }
  auto entry = EntryFromStored(std::move(stored));
  absl::MutexLock lock(&mu_);
  ++preparations_;
  CountPreparationLocked(entry->stats);
  std::shared_ptr<Entry> indexed = IndexLocked(entry);
  if (indexed != entry) *already = true;  // A concurrent store load won.
  AdmitLocked(indexed.get(), RadiusKey(map.options.robot_radius), *std::move(prepared));
  return SummaryLocked(*indexed);
}

absl::StatusOr<MapRegistry::Registration> MapRegistry::Register(const CanonicalMap& map) {
  return RegisterVersion(map, MapVersion());
}

absl::StatusOr<MapRegistry::Registration> MapRegistry::RegisterVersion(
    const CanonicalMap& map, const MapVersion& version, std::shared_ptr<const PreparedMap> parent) {
  std::shared_ptr<PendingRegistration> pending;
  bool mine = false;
  {
    absl::MutexLock lock(&mu_);
    if (auto it = index_.find(map.id); it != index_.end()) {
      return Registration{SummaryLocked(*it->second), true};
    }
    auto [it, inserted] = pending_.try_emplace(map.id, nullptr);
    if (inserted) {
      it->second = std::make_shared<PendingRegistration>();
      mine = true;
    }
    pending = it->second;
  }
  if (!mine) {
    pending->done.WaitForNotification();
    if (!pending->result.ok()) return pending->result.status();
    return Registration{*pending->result, true};
  }
  bool already = false;
  absl::StatusOr<MapSummary> result = DoRegister(map, version, parent.get(), &already);
  {
    absl::MutexLock lock(&mu_);
    pending_.erase(map.id);
  }
  pending->result = result;
  pending->done.Notify();
  if (!result.ok()) return result.status();
  if (!already && result->version.is_version()) {
    Emit({MapEvent{MapEvent::Kind::kNewVersion, *result}});
  }
  return Registration{*std::move(result), already};
}

absl::StatusOr<MapSummary> MapRegistry::Get(absl::string_view id) {
  const MapStore* store = options_.store;
  {
    absl::MutexLock lock(&mu_);
    auto it = index_.find(id);
    if (it != index_.end()) {
      if (store == nullptr) return SummaryLocked(*it->second);
    }
  }
  if (store != nullptr && !store->Contains(id)) {
    // Deleted through another replica: forget it here too.
    absl::MutexLock lock(&mu_);
    if (pending_.contains(id)) return NotFound(id);
    EraseLocked(id);
    return NotFound(id);
  }
  auto entry = FindOrLoad(id, StopCondition());
  if (!entry.ok()) return entry.status();
  absl::MutexLock lock(&mu_);
  return SummaryLocked(**entry);
}

std::vector<MapSummary> MapRegistry::List() {
  ExpireDue();
  if (const MapStore* store = options_.store) {
    const std::vector<std::string> ids = store->ListIds();
    std::vector<std::string> missing, gone;
    {
      absl::MutexLock lock(&mu_);
      for (const auto& [id, entry] : index_) {
        if (!std::binary_search(ids.begin(), ids.end(), id)) gone.push_back(id);
      }
      for (const std::string& id : ids) {
        if (!index_.contains(id)) missing.push_back(id);
      }
    }
    // Registered after the directory was read? Then its file exists now.
    gone.erase(std::remove_if(gone.begin(), gone.end(),
                              [&](const std::string& id) { return store->Contains(id); }),
               gone.end());
    // Gone through another replica: deleted, or expired there first.
    std::vector<MapEvent> events;
    if (!gone.empty()) {
      const int64_t now = absl::ToUnixMillis(Now());
      absl::MutexLock lock(&mu_);
      for (const std::string& id : gone) {
        auto it = index_.find(id);
        if (it == index_.end()) continue;
        MapEvent e;
        e.summary = SummaryLocked(*it->second);
        e.kind = it->second->version.ExpiredAt(now) ? MapEvent::Kind::kExpired
                                                    : MapEvent::Kind::kDeleted;
        events.push_back(std::move(e));
        EraseLocked(id);
      }
    }
    for (const std::string& id : missing) (void)FindOrLoad(id, StopCondition());
    Emit(events);
  }
  std::vector<MapSummary> out;
  absl::MutexLock lock(&mu_);
  out.reserve(index_.size());
  for (const auto& [id, entry] : index_) out.push_back(SummaryLocked(*entry));
  std::sort(out.begin(), out.end(),
            [](const MapSummary& a, const MapSummary& b) { return a.id < b.id; });
  return out;
}

absl::Status MapRegistry::Delete(absl::string_view id) {
  bool found = false;
  MapEvent event;
  event.kind = MapEvent::Kind::kDeleted;
  event.summary.id = std::string(id);
  {
    absl::MutexLock lock(&mu_);
    if (auto it = index_.find(id); it != index_.end()) {
      found = true;
      event.summary = SummaryLocked(*it->second);
    }
    EraseLocked(id);
  }
  if (options_.store != nullptr) {
    absl::Status s = options_.store->Remove(id);
    if (s.ok()) {
      found = true;
    } else if (!absl::IsNotFound(s)) {
      return s;
    }
  }
  if (!found) return NotFound(id);
  Emit({event});
  return absl::OkStatus();
}

RegistryStats MapRegistry::Stats() const {
  absl::MutexLock lock(&mu_);
  RegistryStats s;
  s.registered_maps = index_.size();
  s.prepared_maps = lru_.size();
  s.cache_bytes = cache_bytes_;
  s.cache_limit_bytes = options_.cache_bytes;
  s.hits = hits_;
  s.misses = misses_;
  s.evictions = evictions_;
  s.preparations = preparations_;
  s.inflate_seconds = prepared_time_.inflate_ms * 1e-3;
  s.raster_seconds = prepared_time_.raster_ms * 1e-3;
  s.skeleton_seconds = prepared_time_.skeleton_ms * 1e-3;
  s.corner_graph_seconds = prepared_time_.corner_graph_ms * 1e-3;
  s.preparation_failures = preparation_failures_;
  s.store_loads = store_loads_;
  s.updates = updates_;
  s.update_seconds = update_seconds_;
  s.expirations = expirations_;
  for (const auto& [id, entry] : index_) s.versions_held += entry->version.is_version() ? 1 : 0;
  return s;
}

}  // namespace dpnav::server
