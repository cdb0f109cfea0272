// The server's Prometheus metrics: counters and latency histograms recorded
// by the RPC handlers, plus gauges read at scrape time from registered
// collectors (queue depth, cache bytes, ...). Render() writes the Prometheus
// text exposition format (version 0.0.4).
//
// Thread-safe: recording takes a short mutex; collectors are called under it
// during Render() and must not call back into Metrics.
#ifndef DPNAV_SERVER_METRICS_H_
#define DPNAV_SERVER_METRICS_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"

namespace dpnav::server {

// Fixed-bucket histogram (seconds). Not synchronized: Metrics guards it.
class Histogram {
 public:
  explicit Histogram(std::vector<double> bounds);
  void Observe(double v);
  // Appends the _bucket/_sum/_count lines; `labels` like `method="X"` or "".
  void Render(absl::string_view name, absl::string_view labels, std::string* out) const;
  uint64_t count() const { return count_; }

 private:
  std::vector<double> bounds_;
  std::vector<uint64_t> counts_;  // Per bucket (not cumulative); last = +Inf.
  double sum_ = 0;
  uint64_t count_ = 0;
};

// Helpers for collectors: one gauge/counter sample with HELP and TYPE lines.
void AppendGauge(std::string* out, absl::string_view name, absl::string_view help, double value);
void AppendCounter(std::string* out, absl::string_view name, absl::string_view help, double value);

class Metrics {
 public:
  using Collector = std::function<void(std::string* out)>;

  Metrics();

  // One answered RPC: method ("PlanPath"), final gRPC code name, latency.
  void RecordRpc(absl::string_view method, absl::string_view code, double seconds);
  // One planned query: planner name, outcome name, planning time.
  void RecordPlan(absl::string_view planner, absl::string_view outcome, double seconds);
  // Time a job waited in the planning queue.
  void RecordQueueWait(double seconds);
  void AddCollector(Collector collector);

  // Total RPCs recorded for `method` with `code` (tests, logs).
  uint64_t RpcCount(absl::string_view method, absl::string_view code) const;
  uint64_t PlanCount(absl::string_view planner, absl::string_view outcome) const;

  std::string Render() const;

 private:
  mutable absl::Mutex mu_;
  // Ordered maps give a stable exposition order.
  std::map<std::pair<std::string, std::string>, uint64_t> rpcs_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, Histogram> rpc_latency_ ABSL_GUARDED_BY(mu_);
  std::map<std::pair<std::string, std::string>, uint64_t> plans_ ABSL_GUARDED_BY(mu_);
  std::map<std::string, Histogram> plan_latency_ ABSL_GUARDED_BY(mu_);
  Histogram queue_wait_ ABSL_GUARDED_BY(mu_);
  std::vector<Collector> collectors_ ABSL_GUARDED_BY(mu_);
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_METRICS_H_
