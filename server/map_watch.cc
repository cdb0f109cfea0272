#include "server/map_watch.h"

#include <deque>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "server/planner_service.h"
#include "server/untrusted_text.h"

namespace dpnav::server {
namespace {

// Ids whose end (expiry, deletion) was reported, kept to report it once.
constexpr size_t kMaxEndedRemembered = 100000;

v1::WatchMapEvent::Kind ToProtoKind(MapEvent::Kind kind) {
  switch (kind) {
    case MapEvent::Kind::kNewVersion:
      return v1::WatchMapEvent::KIND_NEW_VERSION;
    case MapEvent::Kind::kExpired:
      return v1::WatchMapEvent::KIND_EXPIRED;
    case MapEvent::Kind::kDeleted:
      return v1::WatchMapEvent::KIND_DELETED;
  }
  return v1::WatchMapEvent::KIND_UNSPECIFIED;
}

class WatchReactor final : public grpc::ServerWriteReactor<v1::WatchMapEvent> {
 public:
  WatchReactor(MapWatchHub* hub, const std::string& map_id, const grpc::Status& status)
      : hub_(hub), max_pending_(hub != nullptr ? hub->options().max_pending : 0) {
    if (!status.ok()) {
      FinishOnce(grpc::Status(status.error_code(), EscapeUntrusted(status.error_message())));
      return;
    }
    token_ = hub_->Subscribe(map_id, [this](const v1::WatchMapEvent& e) { Push(e); });
    if (token_ == 0) {
      FinishOnce(grpc::Status(
          grpc::StatusCode::RESOURCE_EXHAUSTED,
          absl::StrCat("at most ", hub_->options().max_watchers, " WatchMap streams at once")));
      return;
    }
    v1::WatchMapEvent hello;
    hello.set_kind(v1::WatchMapEvent::KIND_WATCHING);
    hello.set_map_id(map_id);
    hello.set_watched_id(map_id);
    hello.set_unix_ms(absl::ToUnixMillis(absl::Now()));
    Push(hello);
  }

  void OnWriteDone(bool ok) override {
    absl::MutexLock lock(&mu_);
    writing_ = false;
    if (!ok) {
      // The stream broke (client gone): nothing more can be written.
      finish_ = grpc::Status(grpc::StatusCode::CANCELLED, "the stream broke");
    }
    WriteNextLocked();
  }

  void OnCancel() override {
    if (token_ != 0) hub_->Unsubscribe(token_);
    FinishOnce(grpc::Status::CANCELLED);
  }

  void OnDone() override {
    if (token_ != 0) hub_->Unsubscribe(token_);
    delete this;
  }

 private:
  void Push(const v1::WatchMapEvent& event) {
    absl::MutexLock lock(&mu_);
    if (finish_) return;
    if (queue_.size() >= max_pending_) {
      queue_.clear();
      finish_ = grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                             absl::StrCat("the watcher fell behind by more than ", max_pending_,
                                          " events; watch again"));
    } else {
      queue_.push_back(event);
    }
    WriteNextLocked();
  }

  void FinishOnce(grpc::Status status) {
    absl::MutexLock lock(&mu_);
    if (!finish_) finish_ = std::move(status);
    queue_.clear();
    WriteNextLocked();
  }

  // One write at a time; Finish only once no write is outstanding.
  void WriteNextLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (writing_ || finished_) return;
    if (finish_) {
      finished_ = true;
      Finish(*finish_);
      return;
    }
    if (queue_.empty()) return;
    current_ = std::move(queue_.front());
    queue_.pop_front();
    writing_ = true;
    StartWrite(&current_);
  }

  MapWatchHub* const hub_;
  const size_t max_pending_;
  uint64_t token_ = 0;
  absl::Mutex mu_;
  std::deque<v1::WatchMapEvent> queue_ ABSL_GUARDED_BY(mu_);
  v1::WatchMapEvent current_ ABSL_GUARDED_BY(mu_);
  bool writing_ ABSL_GUARDED_BY(mu_) = false;
  bool finished_ ABSL_GUARDED_BY(mu_) = false;
  std::optional<grpc::Status> finish_ ABSL_GUARDED_BY(mu_);
};

}  // namespace

grpc::ServerWriteReactor<v1::WatchMapEvent>* NewWatchReactor(MapWatchHub* hub,
                                                             const std::string& map_id,
                                                             const grpc::Status& status) {
  return new WatchReactor(hub, map_id, status);
}

void MapWatchHub::StartPolling(MapRegistry* registry) {
  PollOnce(registry);
  poller_ = std::thread([this, registry] {
    absl::MutexLock lock(&mu_);
    while (!stop_) {
      // A timed wait on the stop flag: the poll period, ended early by Stop.
      mu_.AwaitWithTimeout(absl::Condition(&stop_), options_.poll_interval);
      if (stop_) break;
      mu_.Unlock();
      PollOnce(registry);
      mu_.Lock();
    }
  });
}

void MapWatchHub::StopPolling() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  if (poller_.joinable()) poller_.join();
}

void MapWatchHub::PollOnce(MapRegistry* registry) {
  // Expiries due here (reported through Publish).
  registry->ExpireDue();
  const MapStore* store = registry->store();
  if (store == nullptr) return;
  // Versions another replica made, expired or deleted: the store's directory
  // against what this hub has seen. Only new files are read, once each, and
  // without indexing them in the registry.
  const std::vector<std::string> ids = store->ListIds();
  const int64_t now = absl::ToUnixMillis(absl::Now());
  std::vector<std::string> fresh, due;
  std::vector<MapEvent> gone;
  {
    absl::MutexLock lock(&mu_);
    const absl::flat_hash_set<std::string> present(ids.begin(), ids.end());
    for (const std::string& id : ids) {
      if (seen_files_.insert(id).second && primed_) fresh.push_back(id);
    }
    for (auto it = seen_files_.begin(); it != seen_files_.end();) {
      if (present.contains(*it)) {
        ++it;
        continue;
      }
      if (auto r = reported_.find(*it); r != reported_.end()) {
        MapEvent e;
        e.summary = r->second;
        e.kind =
            r->second.version.ExpiredAt(now) ? MapEvent::Kind::kExpired : MapEvent::Kind::kDeleted;
        gone.push_back(std::move(e));
      }
      seen_files_.erase(it++);
    }
    for (const auto& [id, summary] : reported_) {
      if (summary.version.ExpiredAt(now) && present.contains(id)) due.push_back(id);
    }
    primed_ = true;
  }
  for (const std::string& id : fresh) {
    auto stored = store->Get(id);
    if (!stored.ok() || !stored->version.is_version()) continue;
    MapEvent e;
    e.kind = MapEvent::Kind::kNewVersion;
    MapSummary& m = e.summary;
    m.id = stored->id;
    m.name = MapName(*stored->map);
    m.kind = std::string(MapKindName(*stored->map));
    m.source = stored->source;
    m.bounds = MapBounds(*stored->map);
    m.options = stored->options;
    m.stats = stored->stats;
    m.version = stored->version;
    Publish(e);
  }
  for (const MapEvent& e : gone) Publish(e);
  // Expired but still in the store (its replica is gone): the registry
  // removes it when asked for it, and reports the expiry.
  for (const std::string& id : due) (void)registry->Get(id);
}

void MapWatchHub::Publish(const MapEvent& e) {
  absl::MutexLock lock(&mu_);
  const std::string& id = e.summary.id;
  if (e.kind == MapEvent::Kind::kNewVersion) {
    if (!reported_.try_emplace(id, e.summary).second) return;
    seen_files_.insert(id);
    ended_.erase(id);
  } else {
    // Reported once, though the registry and the directory may both see it.
    if (!ended_.insert(id).second) return;
    if (ended_.size() > kMaxEndedRemembered) ended_.clear();
    reported_.erase(id);
    seen_files_.erase(id);
  }
  v1::WatchMapEvent event;
  event.set_kind(ToProtoKind(e.kind));
  event.set_map_id(id);
  if (e.kind == MapEvent::Kind::kNewVersion) ToProtoInfo(e.summary, event.mutable_info());
  event.set_unix_ms(absl::ToUnixMillis(absl::Now()));
  DeliverLocked(event, e.summary);
}

void MapWatchHub::DeliverLocked(const v1::WatchMapEvent& event, const MapSummary& about) {
  for (auto& [token, w] : watchers_) {
    if (w.map_id != about.id && w.map_id != about.version.parent_id &&
        w.map_id != about.version.base_id) {
      continue;
    }
    v1::WatchMapEvent copy = event;
    copy.set_watched_id(w.map_id);
    w.sink(copy);
    ++events_sent_;
  }
}

uint64_t MapWatchHub::Subscribe(const std::string& map_id, Sink sink) {
  absl::MutexLock lock(&mu_);
  if (watchers_.size() >= options_.max_watchers) return 0;
  const uint64_t token = next_token_++;
  watchers_.emplace(token, Watcher{map_id, std::move(sink)});
  return token;
}

void MapWatchHub::Unsubscribe(uint64_t token) {
  absl::MutexLock lock(&mu_);
  watchers_.erase(token);
}

size_t MapWatchHub::watchers() const {
  absl::MutexLock lock(&mu_);
  return watchers_.size();
}

uint64_t MapWatchHub::events_sent() const {
  absl::MutexLock lock(&mu_);
  return events_sent_;
}

}  // namespace dpnav::server
