// Map updates mixed into a dpnav-loadtest run (`run --update-every-ms T`):
// a thread sends UpdateMap on the run's map every T ms, alternately blocking
// and clearing one box, and keeps the id of the latest version so that the
// plans name the map the way a fleet manager would (the newest version).
//
// Each block moves the box by a thousandth of its width per cycle, plus a
// random offset per run below that step: a block that gave back a map already
// held (by this run or an earlier one on the same server) would be answered
// `already_registered` with nothing prepared, and the run would measure no
// preparation at all. Each clear removes exactly the box just blocked and so
// gives back the parent map (answered `already_registered`, its id).
//
// MapUpdater is thread-safe: Start/Stop from the thread running the load,
// LatestId/WindowMark/CountPlan from any sender or completion thread.
#ifndef DPNAV_CLIENT_LOADTEST_UPDATES_H_
#define DPNAV_CLIENT_LOADTEST_UPDATES_H_

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "client/loadtest/histogram.h"
#include "client/loadtest/replay.h"
#include "dpnav/client.h"
#include "nlohmann/json.hpp"

namespace dpnav::loadtest {

// `--update-box X0,Y0,X1,Y1`: four finite numbers with X0 < X1 and Y0 < Y1
// (INVALID_ARGUMENT otherwise).
absl::StatusOr<v1::Rectangle> ParseUpdateBox(const std::string& text);

// INVALID_ARGUMENT unless the box meets the map's bounds (the rule UpdateMap
// applies, in the map's query coordinates: cells for MovingAI maps).
absl::Status CheckBoxMeetsMap(const v1::Rectangle& box, const v1::MapInfo& info);

// The default box: a square of side 3% of the map's smaller side (or, when
// none fits, 1.5% and then 0.75%), centred on the midpoint of the first of
// the replay's first 64 requests on the map (then on a 16 x 16 grid of the
// bounds) whose square lies inside the map, is free (its outline and
// diagonals pass ValidatePath) and keeps a quarter side plus the robot radius
// away from every start and goal on the map. So a block makes robots detour
// (or finds no path) but never makes a start or goal occupied.
// NOT_FOUND when no candidate fits.
absl::StatusOr<v1::Rectangle> ChooseUpdateBox(Client& client, const v1::MapInfo& info,
                                              const std::vector<ReplayRequest>& requests);

struct UpdateReport {
  double every_ms = 0;
  v1::Rectangle box;
  std::string base_id;
  std::string last_id;  // The latest version when the run ended.
  int64_t count = 0;    // UpdateMap calls answered.
  int64_t ok = 0;
  int64_t new_versions = 0;               // OK and not already_registered.
  int64_t already_registered = 0;         // OK, the result was a map already held.
  int64_t late = 0;                       // Started more than one period behind schedule.
  std::map<std::string, int64_t> errors;  // gRPC status name -> count.
  std::map<std::string, std::string> first_error;
  Histogram latency_ns;
  double span_s = 0;  // From Start to Stop.
  // Plans by what they named and when they ran: key = the planning outcome
  // of an OK reply, or the gRPC status name of an error.
  int64_t plans_on_version = 0;  // Named a version made during the run.
  int64_t plans_on_base = 0;
  std::map<std::string, int64_t> plans_during;   // An UpdateMap was in flight.
  std::map<std::string, int64_t> plans_outside;  // None was.
  Histogram plan_latency_during_ns;              // As the run's latency_us.
  Histogram plan_latency_outside_ns;
};

class MapUpdater {
 public:
  MapUpdater(LiveMapClient& live, std::string base_id, v1::Rectangle box, double every_ms);
  ~MapUpdater();  // Stops.
  MapUpdater(const MapUpdater&) = delete;
  MapUpdater& operator=(const MapUpdater&) = delete;

  void Start();
  void Stop();  // Waits for an UpdateMap in flight; idempotent.

  const std::string& base_id() const { return base_id_; }
  std::string LatestId() const;
  // Odd while an UpdateMap is in flight; moves on at its start and its end.
  int64_t WindowMark() const { return window_.load(std::memory_order_acquire); }
  // A plan sent at mark `sent_mark` answered with `key` after `latency_ns`.
  void CountPlan(int64_t sent_mark, bool on_version, const std::string& key, uint64_t latency_ns);
  UpdateReport Report() const;

 private:
  void Loop();
  void UpdateOnce(int64_t k);

  LiveMapClient& live_;
  const std::string base_id_;
  const v1::Rectangle box_;
  const double every_ms_;
  const int salt_;  // This run's offset of the box (see updates.cc).
  std::thread thread_;
  std::atomic<int64_t> window_{0};

  mutable absl::Mutex mu_;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  std::string latest_id_ ABSL_GUARDED_BY(mu_);
  UpdateReport report_ ABSL_GUARDED_BY(mu_);
  int64_t started_ns_ ABSL_GUARDED_BY(mu_) = 0;
};

// The report's `updates` block (keys in client/README.md) and its lines.
nlohmann::ordered_json UpdatesJson(const UpdateReport& report);
std::string UpdatesText(const UpdateReport& report);

}  // namespace dpnav::loadtest

#endif  // DPNAV_CLIENT_LOADTEST_UPDATES_H_
