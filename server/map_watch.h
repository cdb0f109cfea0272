// WatchMap: the hub that tells watchers about a live map's versions, and the
// stream reactor that writes the events.
//
// Events come from two places: the registry's own updates, expiries and
// deletions (MapRegistry::Options::on_event -> Publish, at once), and a poll
// every `poll_interval` (PollOnce: the registry's expiries due, then the
// shared store's directory against the files seen before: new version files
// are read once, without loading them into the registry, and versions whose
// file went are reported expired or deleted). Each server reports a version's
// creation and its end once. A watcher of map M hears about every version whose parent or base
// is M, and about M's own expiry or deletion.
//
// Bounds: at most `max_watchers` streams (more: RESOURCE_EXHAUSTED), each
// with at most `max_pending` events not yet written (a watcher that falls
// further behind is finished with RESOURCE_EXHAUSTED and may watch again).
// Reactors never block: sinks only queue an event and start a write.
//
// Thread-safe. The hub's mutex is held while sinks run (so Unsubscribe()
// returning means no sink call is in progress or will follow); sinks must not
// call back into the hub.
#ifndef DPNAV_SERVER_MAP_WATCH_H_
#define DPNAV_SERVER_MAP_WATCH_H_

#include <cstdint>
#include <functional>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "server/map_registry.h"

namespace dpnav::server {

class MapWatchHub {
 public:
  struct Options {
    absl::Duration poll_interval = absl::Milliseconds(200);
    size_t max_watchers = 1024;
    size_t max_pending = 1024;
  };
  using Sink = std::function<void(const v1::WatchMapEvent&)>;

  explicit MapWatchHub(Options options) : options_(options) {}
  ~MapWatchHub() { StopPolling(); }
  MapWatchHub(const MapWatchHub&) = delete;
  MapWatchHub& operator=(const MapWatchHub&) = delete;

  const Options& options() const { return options_; }

  // Starts the poll thread over `registry` (not owned; outlives the hub's
  // thread). The first poll only learns what exists.
  void StartPolling(MapRegistry* registry);
  void StopPolling();
  // One poll (the thread's step; tests call it directly).
  void PollOnce(MapRegistry* registry);

  // What the registry reports.
  void Publish(const MapEvent& event);

  // 0 when max_watchers streams are open.
  uint64_t Subscribe(const std::string& map_id, Sink sink);
  void Unsubscribe(uint64_t token);
  size_t watchers() const;
  uint64_t events_sent() const;

 private:
  struct Watcher {
    std::string map_id;
    Sink sink;
  };
  void DeliverLocked(const v1::WatchMapEvent& event, const MapSummary& about)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const Options options_;
  mutable absl::Mutex mu_;
  absl::flat_hash_map<uint64_t, Watcher> watchers_ ABSL_GUARDED_BY(mu_);
  // Versions announced (until they go), and every store file seen.
  absl::flat_hash_map<std::string, MapSummary> reported_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_set<std::string> seen_files_ ABSL_GUARDED_BY(mu_);
  absl::flat_hash_set<std::string> ended_ ABSL_GUARDED_BY(mu_);
  bool primed_ ABSL_GUARDED_BY(mu_) = false;
  uint64_t next_token_ ABSL_GUARDED_BY(mu_) = 1;
  uint64_t events_sent_ ABSL_GUARDED_BY(mu_) = 0;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::thread poller_;
};

// The WatchMap reactor: finishes at once with `status` when it is not OK;
// otherwise subscribes to `hub` for `map_id`, writes a KIND_WATCHING event,
// then every event until the client cancels or the server shuts down.
grpc::ServerWriteReactor<v1::WatchMapEvent>* NewWatchReactor(MapWatchHub* hub,
                                                             const std::string& map_id,
                                                             const grpc::Status& status);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_MAP_WATCH_H_
