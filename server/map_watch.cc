#include "server/map_watch.h"

#include <deque>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "server/planner_service.h"
#include "server/untrusted_text.h"

namespace dpnav::server {
namespace {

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
  // List() expires what is due and reconciles with the store, reporting
  // expiries and removals through Publish; what is left to find here are
  // versions written by other replicas.
  const std::vector<MapSummary> maps = registry->List();
  absl::MutexLock lock(&mu_);
  const bool announce = primed_;
  primed_ = true;
  for (const MapSummary& m : maps) {
    if (!m.version.is_version() || reported_.contains(m.id)) continue;
    reported_.insert(m.id);
    if (!announce) continue;
    v1::WatchMapEvent event;
    event.set_kind(v1::WatchMapEvent::KIND_NEW_VERSION);
    event.set_map_id(m.id);
    ToProtoInfo(m, event.mutable_info());
    event.set_unix_ms(absl::ToUnixMillis(absl::Now()));
    DeliverLocked(event, m);
  }
}

void MapWatchHub::Publish(const MapEvent& e) {
  absl::MutexLock lock(&mu_);
  const std::string& id = e.summary.id;
  if (e.kind == MapEvent::Kind::kNewVersion) {
    if (!reported_.insert(id).second) return;
  } else {
    reported_.erase(id);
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
