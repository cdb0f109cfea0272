#include "server/metrics.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace dpnav::server {
namespace {

// 50 us .. 30 s: an empty RPC to a large batch.
std::vector<double> LatencyBuckets() {
  return {0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
          0.05,    0.1,    0.25,    0.5,    1,     2.5,    5,     10,   30};
}

std::string Number(double v) { return absl::StrFormat("%.10g", v); }

void Header(std::string* out, absl::string_view name, absl::string_view help,
            absl::string_view type) {
  absl::StrAppend(out, "# HELP ", name, " ", help, "\n# TYPE ", name, " ", type, "\n");
}

}  // namespace

Histogram::Histogram(std::vector<double> bounds)
    : bounds_(std::move(bounds)), counts_(bounds_.size() + 1, 0) {}

void Histogram::Observe(double v) {
  const size_t k = std::lower_bound(bounds_.begin(), bounds_.end(), v) - bounds_.begin();
  ++counts_[k];
  sum_ += v;
  ++count_;
}

void Histogram::Render(absl::string_view name, absl::string_view labels, std::string* out) const {
  const std::string sep = labels.empty() ? "" : ",";
  uint64_t cumulative = 0;
  for (size_t k = 0; k < bounds_.size(); ++k) {
    cumulative += counts_[k];
    absl::StrAppend(out, name, "_bucket{", labels, sep, "le=\"", Number(bounds_[k]), "\"} ",
                    cumulative, "\n");
  }
  cumulative += counts_.back();
  absl::StrAppend(out, name, "_bucket{", labels, sep, "le=\"+Inf\"} ", cumulative, "\n");
  const std::string braces = labels.empty() ? "" : absl::StrCat("{", labels, "}");
  absl::StrAppend(out, name, "_sum", braces, " ", Number(sum_), "\n");
  absl::StrAppend(out, name, "_count", braces, " ", count_, "\n");
}

void AppendGauge(std::string* out, absl::string_view name, absl::string_view help, double value) {
  Header(out, name, help, "gauge");
  absl::StrAppend(out, name, " ", Number(value), "\n");
}

void AppendCounter(std::string* out, absl::string_view name, absl::string_view help, double value) {
  Header(out, name, help, "counter");
  absl::StrAppend(out, name, " ", Number(value), "\n");
}

Metrics::Metrics() : queue_wait_(LatencyBuckets()) {}

void Metrics::RecordRpc(absl::string_view method, absl::string_view code, double seconds) {
  absl::MutexLock lock(&mu_);
  ++rpcs_[{std::string(method), std::string(code)}];
  auto it = rpc_latency_.find(std::string(method));
  if (it == rpc_latency_.end()) {
    it = rpc_latency_.emplace(std::string(method), Histogram(LatencyBuckets())).first;
  }
  it->second.Observe(seconds);
}

void Metrics::RecordPlan(absl::string_view planner, absl::string_view outcome, double seconds) {
  absl::MutexLock lock(&mu_);
  ++plans_[{std::string(planner), std::string(outcome)}];
  auto it = plan_latency_.find(std::string(planner));
  if (it == plan_latency_.end()) {
    it = plan_latency_.emplace(std::string(planner), Histogram(LatencyBuckets())).first;
  }
  it->second.Observe(seconds);
}

void Metrics::RecordQueueWait(double seconds) {
  absl::MutexLock lock(&mu_);
  queue_wait_.Observe(seconds);
}

void Metrics::AddCollector(Collector collector) {
  absl::MutexLock lock(&mu_);
  collectors_.push_back(std::move(collector));
}

uint64_t Metrics::RpcCount(absl::string_view method, absl::string_view code) const {
  absl::MutexLock lock(&mu_);
  auto it = rpcs_.find({std::string(method), std::string(code)});
  return it == rpcs_.end() ? 0 : it->second;
}

uint64_t Metrics::PlanCount(absl::string_view planner, absl::string_view outcome) const {
  absl::MutexLock lock(&mu_);
  auto it = plans_.find({std::string(planner), std::string(outcome)});
  return it == plans_.end() ? 0 : it->second;
}

std::string Metrics::Render() const {
  std::string out;
  absl::MutexLock lock(&mu_);
  Header(&out, "dpnav_rpc_requests_total", "RPCs answered, by method and gRPC status code.",
         "counter");
  for (const auto& [key, n] : rpcs_) {
    absl::StrAppend(&out, "dpnav_rpc_requests_total{method=\"", key.first, "\",code=\"", key.second,
                    "\"} ", n, "\n");
  }
  Header(&out, "dpnav_rpc_latency_seconds", "Time from a call's arrival to its answer, by method.",
         "histogram");
  for (const auto& [method, h] : rpc_latency_) {
    h.Render("dpnav_rpc_latency_seconds", absl::StrCat("method=\"", method, "\""), &out);
  }
  Header(&out, "dpnav_plans_total", "Planned queries, by planner and planning outcome.", "counter");
  for (const auto& [key, n] : plans_) {
    absl::StrAppend(&out, "dpnav_plans_total{planner=\"", key.first, "\",outcome=\"", key.second,
                    "\"} ", n, "\n");
  }
  Header(&out, "dpnav_plan_seconds", "Planning time of one query, by planner.", "histogram");
  for (const auto& [planner, h] : plan_latency_) {
    h.Render("dpnav_plan_seconds", absl::StrCat("planner=\"", planner, "\""), &out);
  }
  Header(&out, "dpnav_queue_wait_seconds", "Time planning jobs waited for a worker.", "histogram");
  queue_wait_.Render("dpnav_queue_wait_seconds", "", &out);
  for (const Collector& c : collectors_) c(&out);
  return out;
}

}  // namespace dpnav::server
