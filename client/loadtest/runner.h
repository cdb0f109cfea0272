// The load generator of dpnav-loadtest: sends the requests of a replay to a
// server through one dpnav::Client, in one of three modes, and measures.
//
// - kReplay: request i at its recorded arrival offset divided by `speed`
//   (open loop; the replay repeats when --requests/--duration ask for more).
// - kRate: request i at i / rate seconds (open loop).
// - kClosed: `concurrency` requests in flight, each completion sends the next.
//
// Open-loop latency is measured from the INTENDED send time, so a slow
// server or a stalled sender shows up in the figures instead of silently
// thinning the load (no coordinated omission). Closed-loop latency is from
// the actual send.
//
// RunLoad blocks until every sent request has completed. It is not meant to
// be called concurrently on one Client (each run measures the Client alone).
#ifndef DPNAV_CLIENT_LOADTEST_RUNNER_H_
#define DPNAV_CLIENT_LOADTEST_RUNNER_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/loadtest/histogram.h"
#include "client/loadtest/replay.h"
#include "client/loadtest/updates.h"
#include "dpnav/client.h"
#include "nlohmann/json.hpp"

namespace dpnav::loadtest {

struct RunOptions {
  enum class Mode { kReplay, kRate, kClosed };
  Mode mode = Mode::kReplay;
  double speed = 1.0;     // kReplay.
  double rate = 0;        // kRate: requests per second.
  int concurrency = 1;    // kClosed.
  double duration_s = 0;  // > 0: stop sending after this long.
  int64_t requests = 0;   // > 0: send this many. Neither: the replay once.
  // Send Ping (the empty RPC) instead of the recorded requests.
  bool empty = false;
  int ping_payload_bytes = 0;
  // Ping with via_pool: the empty RPC plus one hop through the server's
  // planning pool (measures the hop alone).
  bool ping_via_pool = false;
  // Open loop: the sender waits while this many are in flight (the wait is
  // still counted in the latency, measured from the intended time).
  int64_t max_in_flight = 10000;
  bool progress = true;  // The live line on stderr, at most once a second.
  std::string label = "run";
  // Not null: a PlanPath on the updater's base map names its latest version
  // instead, and each plan's answer is counted in the updater's report.
  MapUpdater* updater = nullptr;
};

struct RunReport {
  std::string mode;
  int64_t sent = 0;
  int64_t completed = 0;
  int64_t ok = 0;
  std::map<std::string, int64_t> status;    // gRPC status name -> count (OK included).
  std::map<std::string, int64_t> outcomes;  // Planning outcome -> count (OK replies).
  Histogram latency_ns;
  // The same latencies split by gRPC status name: how fast accepted calls
  // were answered apart from how fast rejections (RESOURCE_EXHAUSTED, ...)
  // came back.
  std::map<std::string, Histogram> latency_by_status_ns;
  // Per status, from the ACTUAL send (not the intended time): how long the
  // server took to answer, without the sender's lag behind an open-loop
  // schedule (e.g. how quickly RESOURCE_EXHAUSTED came back).
  std::map<std::string, Histogram> service_by_status_ns;
  Histogram send_lag_ns;        // Actual minus intended send time (open loop).
  double elapsed_s = 0;         // From the start to the last completion.
  double send_span_s = 0;       // First to last actual send.
  double intended_span_s = 0;   // First to last intended send.
  double asked_rps = 0;         // 0: not applicable (closed loop).
  int64_t reregistrations = 0;  // Maps registered again after NOT_FOUND.
  // The first error message seen per gRPC status name: what a failed run's
  // report shows of why (a count alone does not tell "shutting down" from a
  // lost connection).
  std::map<std::string, std::string> first_error;
  // What the server reported in each OK PlanPath reply (queue_us, plan_us),
  // in microseconds: separates planning from the RPC's own cost.
  Histogram server_queue_us;
  Histogram server_plan_us;
  // CPU time of this process (all threads: the sender and gRPC's) during the
  // run: on a shared machine the load generator competes with the server.
  double client_cpu_s = 0;

  double throughput_rps() const { return elapsed_s > 0 ? completed / elapsed_s : 0; }
  double achieved_rps() const {
    return send_span_s > 0 && sent > 1 ? (sent - 1) / send_span_s : throughput_rps();
  }
  int64_t errors() const { return completed - ok; }
  // Adds another run of the same kind (rounds of an alternating benchmark).
  void Merge(const RunReport& other);
};

absl::StatusOr<RunReport> RunLoad(Client& client, const std::vector<ReplayRequest>& requests,
                                  const RunOptions& options);

// The report as JSON: requests, ok, errors {name: count}, status, outcomes,
// throughput_rps, asked_rps, achieved_rps, duration_s, latency_us {min, p50,
// p90, p99, p999, max, mean}, latency_by_status_us {name: {count, p50, p99,
// max}}, service_by_status_us (the same from the actual send), send_lag_us
// {p50, p99, max}, reregistrations, first_error {name: message}.
nlohmann::ordered_json ReportJson(const RunReport& report);
// A few lines for people.
std::string ReportText(const RunReport& report);

}  // namespace dpnav::loadtest

#endif  // DPNAV_CLIENT_LOADTEST_RUNNER_H_
