// Reservations (dpnav.v1 PlanPath with `reserve`, ReleasePath, and the
// broken_reservations of UpdateMap): robots' timed paths kept per map id in
// this server's memory, so that robots planned one call at a time compose
// into a conflict-free fleet (core/fleet/reserve.h plans each one around the
// others). Replicas do not share them (README "Reservations").
//
// Times are unix milliseconds on the server's clock: a reservation's path
// starts at its departure, and the robot then holds its goal until the
// reservation is released or expires (arrival plus the hold). Expired
// reservations are dropped whenever their map's reservations are read.
//
// ReservationBook is thread-safe (one mutex); the job functions are too.
// Adding is optimistic: a plan made on a snapshot is kept only if no other
// reservation was added to the map since (else the caller plans again), so no
// worker waits for another's planning.
#ifndef DPNAV_SERVER_RESERVATIONS_H_
#define DPNAV_SERVER_RESERVATIONS_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "core/fleet/fleet.h"
#include "core/planning/stop_condition.h"
#include "dpnav/v1/dpnav.pb.h"
#include "grpcpp/support/status.h"
#include "server/map_registry.h"
#include "server/metrics.h"

namespace dpnav::server {

// Limits (README "Reservations").
inline constexpr size_t kMaxReservationsPerMap = 1000;
inline constexpr size_t kMaxReservationsTotal = 100000;
inline constexpr double kDefaultHoldS = 60;
inline constexpr double kMaxHoldS = 24 * 3600;
inline constexpr int64_t kMaxDepartPastMs = 10 * 1000;
inline constexpr int64_t kMaxDepartAheadMs = int64_t{24} * 3600 * 1000;
// Plans made on a snapshot another reservation outdated, before ABORTED.
inline constexpr int kReserveAttempts = 4;

struct Reservation {
  std::string id;
  double radius = 0;
  double speed = 1;
  int64_t depart_unix_ms = 0;
  TimedPath path;  // t: seconds after depart_unix_ms.
  int64_t expires_unix_ms = 0;
};

class ReservationBook {
 public:
  struct Snapshot {
    std::vector<Reservation> live;
    uint64_t additions = 0;  // Reservations ever added to the map.
  };

  ReservationBook();

  // The live reservations of `map_id` at `now_ms` (expired ones dropped).
  Snapshot Live(const std::string& map_id, int64_t now_ms);
  // Adds `r` (its id set here) when the map saw no addition since the
  // snapshot (`additions`): else ABORTED. RESOURCE_EXHAUSTED over a limit.
  absl::StatusOr<std::string> Add(const std::string& map_id, Reservation r, uint64_t additions,
                                  int64_t now_ms);
  // NOT_FOUND when the map has no such live reservation.
  absl::Status Release(const std::string& map_id, const std::string& id, int64_t now_ms);
  size_t size() const;

 private:
  struct MapBook {
    std::vector<Reservation> live;
    uint64_t additions = 0;
  };
  void ExpireLocked(MapBook& book, int64_t now_ms) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  mutable absl::Mutex mu_;
  absl::flat_hash_map<std::string, MapBook> maps_ ABSL_GUARDED_BY(mu_);
  size_t total_ ABSL_GUARDED_BY(mu_) = 0;
  uint64_t next_id_ ABSL_GUARDED_BY(mu_) = 1;
  const uint64_t salt_;  // Ids differ between servers and restarts.
};

// The reactor's checks of a PlanPath with `reserve`: radius, speed, hold and
// departure (against `now_ms`), and no tour fields. INVALID_ARGUMENT.
absl::Status CheckReserve(const v1::PlanPathRequest& request, int64_t now_ms);

// PlanPath with `reserve` on a worker: the map (NOT_FOUND), the robot planned
// around the map's live reservations, its own reserved. Per-robot failures
// are outcomes (OK status, no reservation); ABORTED when other reservations
// kept outdating the plan; CANCELLED / DEADLINE_EXCEEDED when `stop` fires.
grpc::Status ReservePathJob(ReservationBook& book, MapRegistry& registry, Metrics* metrics,
                            const v1::PlanPathRequest& request, const StopCondition& stop,
                            absl::Time arrival, v1::PlanPathResponse* response);

// The ids of `map_id`'s live reservations whose path is not free on map
// `new_id` (each checked on its radius's prepared map); an error when a
// prepared map cannot be had.
absl::StatusOr<std::vector<std::string>> BrokenReservations(ReservationBook& book,
                                                            MapRegistry& registry,
                                                            const std::string& map_id,
                                                            const std::string& new_id,
                                                            const StopCondition& stop);

int64_t NowUnixMs();

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_RESERVATIONS_H_
