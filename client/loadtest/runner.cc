// The load generator (see runner.h).
#include "client/loadtest/runner.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"

namespace dpnav::loadtest {
namespace {

using Clock = std::chrono::steady_clock;

int64_t Nanos(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
}
double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// User + system CPU seconds of this process so far.
double ProcessCpuSeconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec * 1e-6; };
  return s(u.ru_utime) + s(u.ru_stime);
}

std::string StatusName(absl::StatusCode code) {
  std::string name = absl::StatusCodeToString(code);
  return name.empty() ? absl::StrCat("CODE_", static_cast<int>(code)) : name;
}

class LoadRun : public std::enable_shared_from_this<LoadRun> {
 public:
  LoadRun(Client& client, const std::vector<ReplayRequest>& requests, const RunOptions& options)
      : client_(client), requests_(requests), options_(options) {}

  RunReport Run() {
    report_.mode = options_.mode == RunOptions::Mode::kReplay ? "replay"
                   : options_.mode == RunOptions::Mode::kRate ? "rate"
                                                              : "closed";
    if (options_.requests > 0) {
      count_limit_ = options_.requests;
    } else if (options_.duration_s <= 0) {
      count_limit_ = static_cast<int64_t>(requests_.size());
    }
    if (options_.duration_s > 0) {
      duration_ = std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(options_.duration_s));
    }
    if (options_.empty) {
      ping_.set_payload(std::string(static_cast<size_t>(options_.ping_payload_bytes), 'x'));
      ping_.set_via_pool(options_.ping_via_pool);
    }
    const int64_t rereg_before = client_.stats().reregistrations;
    const double cpu_before = ProcessCpuSeconds();
    t0_ = Clock::now();
    std::thread progress;
    absl::Notification stop_progress;
    if (options_.progress) {
      progress = std::thread([this, &stop_progress] { ProgressLoop(&stop_progress); });
    }
    if (options_.mode == RunOptions::Mode::kClosed) {
      RunClosed();
    } else {
      RunOpen();
    }
    stop_progress.Notify();
    if (progress.joinable()) progress.join();
    const double cpu_after = ProcessCpuSeconds();

    absl::MutexLock lock(&mu_);
    report_.client_cpu_s = cpu_after - cpu_before;
    report_.elapsed_s = report_.completed > 0 ? Seconds(last_completion_ - t0_) : 0;
    report_.send_span_s = report_.sent > 1 ? Seconds(last_send_ - first_send_) : 0;
    report_.reregistrations = client_.stats().reregistrations - rereg_before;
    return report_;
  }

 private:
  bool ShouldSend(int64_t index, Clock::time_point at) const {
    if (count_limit_ > 0 && index >= count_limit_) return false;
    if (duration_ > Clock::duration::zero() && at - t0_ >= duration_) return false;
    return true;
  }

  // --- Open loop -------------------------------------------------------------
  void RunOpen() {
    const size_t n = requests_.size();
    // Recorded offsets, made monotone (a recording written by many threads
    // may be slightly out of order).
    std::vector<int64_t> offsets(n, 0);
    for (size_t j = 1; j < n; ++j) {
      offsets[j] = std::max(offsets[j - 1],
                            requests_[j].arrival_unix_nanos - requests_[0].arrival_unix_nanos);
    }
    const double span = static_cast<double>(offsets[n - 1]);
    // One replay cycle: its span plus one mean gap before it starts again.
    const double period = n > 1 ? span + span / static_cast<double>(n - 1) : 1e6;
    int64_t last_offset = 0;
    for (int64_t i = 0;; ++i) {
      double offset_ns;
      if (options_.mode == RunOptions::Mode::kRate) {
        offset_ns = static_cast<double>(i) * 1e9 / options_.rate;
      } else {
        const int64_t cycle = i / static_cast<int64_t>(n);
        offset_ns =
            (static_cast<double>(cycle) * period +
             static_cast<double>(offsets[static_cast<size_t>(i % static_cast<int64_t>(n))])) /
            options_.speed;
      }
      const Clock::time_point intended =
          t0_ + std::chrono::nanoseconds(static_cast<int64_t>(offset_ns));
      if (!ShouldSend(i, intended)) break;
      const Clock::time_point now = Clock::now();
      if (intended > now) std::this_thread::sleep_until(intended);
      {
        absl::MutexLock lock(&flight_mu_);
        while (in_flight_ >= options_.max_in_flight) {
          flight_mu_.AwaitWithTimeout(absl::Condition(
                                          +[](LoadRun* r) ABSL_NO_THREAD_SAFETY_ANALYSIS {
                                            return r->in_flight_ < r->options_.max_in_flight;
                                          },
                                          this),
                                      absl::Milliseconds(100));
        }
        ++in_flight_;
      }
      last_offset = static_cast<int64_t>(offset_ns);
      Send(i, intended, /*closed=*/false);
    }
    {
      absl::MutexLock lock(&mu_);
      report_.intended_span_s = report_.sent > 1 ? static_cast<double>(last_offset) / 1e9 : 0;
      if (options_.mode == RunOptions::Mode::kRate) {
        report_.asked_rps = options_.rate;
      } else if (report_.sent > 1 && last_offset > 0) {
        report_.asked_rps = static_cast<double>(report_.sent - 1) * 1e9 / last_offset;
      }
    }
    absl::MutexLock lock(&flight_mu_);
    flight_mu_.Await(absl::Condition(
        +[](int64_t* n) { return *n == 0; }, &in_flight_));
  }

  // --- Closed loop -------------------------------------------------------------
  void RunClosed() {
    trampoline_ = std::thread([this] { TrampolineLoop(); });
    for (int w = 0; w < options_.concurrency; ++w) NextClosed();
    {
      absl::MutexLock lock(&flight_mu_);
      flight_mu_.Await(absl::Condition(
          +[](LoadRun* r) ABSL_NO_THREAD_SAFETY_ANALYSIS {
            return r->retired_ == r->options_.concurrency && r->in_flight_ == 0;
          },
          this));
    }
    {
      absl::MutexLock lock(&tramp_mu_);
      tramp_stop_ = true;
    }
    trampoline_.join();
  }

  // One closed-loop worker's next request, or its retirement.
  void NextClosed() {
    // Completions can run inline when calls fail at once (a dead server):
    // past a small depth, continue on the trampoline thread instead of
    // recursing.
    thread_local int depth = 0;
    if (depth > 16) {
      absl::MutexLock lock(&tramp_mu_);
      ++tramp_pending_;
      return;
    }
    ++depth;
    const int64_t i = next_.fetch_add(1, std::memory_order_relaxed);
    const Clock::time_point now = Clock::now();
    if (ShouldSend(i, now)) {
      {
        absl::MutexLock lock(&flight_mu_);
        ++in_flight_;
      }
      Send(i, now, /*closed=*/true);
    } else {
      absl::MutexLock lock(&flight_mu_);
      ++retired_;
    }
    --depth;
  }

  void TrampolineLoop() {
    for (;;) {
      {
        absl::MutexLock lock(&tramp_mu_);
        tramp_mu_.Await(absl::Condition(
            +[](LoadRun* r)
                 ABSL_NO_THREAD_SAFETY_ANALYSIS { return r->tramp_pending_ > 0 || r->tramp_stop_; },
            this));
        if (tramp_pending_ == 0) return;
        --tramp_pending_;
      }
      NextClosed();
    }
  }

  // --- Both ------------------------------------------------------------------
  // What a completion needs to know about its call.
  struct Sent {
    Clock::time_point intended;
    Clock::time_point sent;
    bool closed = false;
    int64_t mark = 0;         // The updater's window mark at the send.
    bool on_version = false;  // Named a version the updater made.
  };

  void Send(int64_t index, Clock::time_point intended, bool closed) {
    Sent call{intended, Clock::now(), closed};
    {
      absl::MutexLock lock(&mu_);
      if (report_.sent == 0) first_send_ = call.sent;
      last_send_ = std::max(last_send_, call.sent);
      ++report_.sent;
    }
    auto self = shared_from_this();
    if (options_.empty) {
      client_.PingAsync(ping_, [self, call](absl::StatusOr<v1::PingResponse> r) {
        self->Complete(call, r.status(), nullptr, nullptr);
      });
      return;
    }
    const ReplayRequest& request = requests_[static_cast<size_t>(index) % requests_.size()];
    MapUpdater* updater = options_.updater;
    if (updater != nullptr) call.mark = updater->WindowMark();
    if (request.plan_path) {
      v1::PlanPathRequest req = *request.plan_path;
      if (updater != nullptr && req.map_id() == updater->base_id()) {
        req.set_map_id(updater->LatestId());
        call.on_version = req.map_id() != updater->base_id();
      }
      client_.PlanPathAsync(std::move(req), [self, call](absl::StatusOr<v1::PlanPathResponse> r) {
        self->Complete(call, r.status(), r.ok() ? &*r : nullptr, nullptr);
      });
    } else {
      client_.PlanPathsAsync(*request.plan_paths,
                             [self, call](absl::StatusOr<v1::PlanPathsResponse> r) {
                               self->Complete(call, r.status(), nullptr, r.ok() ? &*r : nullptr);
                             });
    }
  }

  void Complete(const Sent& call, const absl::Status& status, const v1::PlanPathResponse* path,
                const v1::PlanPathsResponse* paths) {
    const Clock::time_point now = Clock::now();
    const Clock::time_point intended = call.intended;
    const Clock::time_point sent = call.sent;
    const bool closed = call.closed;
    if (options_.updater != nullptr && !options_.empty && paths == nullptr) {
      options_.updater->CountPlan(
          call.mark, call.on_version,
          path != nullptr ? OutcomeName(path->outcome()) : StatusName(status.code()),
          static_cast<uint64_t>(std::max<int64_t>(0, Nanos(now - intended))));
    }
    {
      absl::MutexLock lock(&mu_);
      const uint64_t latency = static_cast<uint64_t>(std::max<int64_t>(0, Nanos(now - intended)));
      report_.latency_ns.Record(latency);
      report_.latency_by_status_ns[StatusName(status.code())].Record(latency);
      report_.service_by_status_ns[StatusName(status.code())].Record(
          static_cast<uint64_t>(std::max<int64_t>(0, Nanos(now - sent))));
      if (!closed) {
        report_.send_lag_ns.Record(
            static_cast<uint64_t>(std::max<int64_t>(0, Nanos(sent - intended))));
      }
      ++report_.completed;
      ++report_.status[StatusName(status.code())];
      if (status.ok()) {
        ++report_.ok;
      } else {
        report_.first_error.try_emplace(StatusName(status.code()), std::string(status.message()));
      }
      if (path != nullptr) {
        ++report_.outcomes[OutcomeName(path->outcome())];
        report_.server_queue_us.Record(
            static_cast<uint64_t>(std::max<int64_t>(0, path->queue_us())));
        report_.server_plan_us.Record(static_cast<uint64_t>(std::max<int64_t>(0, path->plan_us())));
      }
      if (paths != nullptr) {
        for (const auto& item : paths->results()) ++report_.outcomes[OutcomeName(item.outcome())];
      }
      last_completion_ = std::max(last_completion_, now);
    }
    if (closed) NextClosed();
    absl::MutexLock lock(&flight_mu_);
    --in_flight_;
  }

  void ProgressLoop(absl::Notification* stop) {
    const bool tty = ::isatty(STDERR_FILENO) == 1;
    int64_t last_completed = 0;
    Clock::time_point last = t0_;
    bool printed = false;
    while (!stop->WaitForNotificationWithTimeout(absl::Seconds(1))) {
      const Clock::time_point now = Clock::now();
      int64_t completed, errors, in_flight;
      uint64_t p99;
      {
        absl::MutexLock lock(&mu_);
        completed = report_.completed;
        errors = report_.completed - report_.ok;
        p99 = report_.latency_ns.Quantile(0.99);
      }
      {
        absl::MutexLock lock(&flight_mu_);
        in_flight = in_flight_;
      }
      const double rate =
          static_cast<double>(completed - last_completed) / std::max(1e-9, Seconds(now - last));
      std::fprintf(
          stderr, "%s[%s %5.1fs] %lld done, %.1f req/s, %lld errors, p99 %.3f ms, %lld in flight%s",
          tty ? "\r" : "", options_.label.c_str(), Seconds(now - t0_),
          static_cast<long long>(completed), rate, static_cast<long long>(errors),
          static_cast<double>(p99) / 1e6, static_cast<long long>(in_flight), tty ? "\033[K" : "\n");
      std::fflush(stderr);
      printed = true;
      last_completed = completed;
      last = now;
    }
    if (printed && tty) std::fprintf(stderr, "\n");
  }

  Client& client_;
  const std::vector<ReplayRequest>& requests_;
  const RunOptions options_;
  v1::PingRequest ping_;
  int64_t count_limit_ = 0;
  Clock::duration duration_ = Clock::duration::zero();
  Clock::time_point t0_;
  std::atomic<int64_t> next_{0};

  absl::Mutex mu_;
  RunReport report_ ABSL_GUARDED_BY(mu_);
  Clock::time_point first_send_ ABSL_GUARDED_BY(mu_);
  Clock::time_point last_send_ ABSL_GUARDED_BY(mu_);
  Clock::time_point last_completion_ ABSL_GUARDED_BY(mu_);

  absl::Mutex flight_mu_;
  int64_t in_flight_ ABSL_GUARDED_BY(flight_mu_) = 0;
  int retired_ ABSL_GUARDED_BY(flight_mu_) = 0;

  std::thread trampoline_;
  absl::Mutex tramp_mu_;
  int64_t tramp_pending_ ABSL_GUARDED_BY(tramp_mu_) = 0;
  bool tramp_stop_ ABSL_GUARDED_BY(tramp_mu_) = false;
};

nlohmann::ordered_json CountsJson(const std::map<std::string, int64_t>& counts) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [name, n] : counts) j[name] = n;
  return j;
}

double Us(uint64_t ns) { return std::round(static_cast<double>(ns) / 100.0) / 10.0; }
double Round(double v, double unit) { return std::round(v / unit) * unit; }

}  // namespace

void RunReport::Merge(const RunReport& other) {
  sent += other.sent;
  completed += other.completed;
  ok += other.ok;
  for (const auto& [k, v] : other.status) status[k] += v;
  for (const auto& [k, v] : other.outcomes) outcomes[k] += v;
  latency_ns.Merge(other.latency_ns);
  for (const auto& [k, h] : other.latency_by_status_ns) latency_by_status_ns[k].Merge(h);
  for (const auto& [k, h] : other.service_by_status_ns) service_by_status_ns[k].Merge(h);
  send_lag_ns.Merge(other.send_lag_ns);
  // Rounds run one after another: times add up; rates are then averages.
  const double asked_requests =
      asked_rps * intended_span_s + other.asked_rps * other.intended_span_s;
  elapsed_s += other.elapsed_s;
  send_span_s += other.send_span_s;
  intended_span_s += other.intended_span_s;
  asked_rps = intended_span_s > 0 ? asked_requests / intended_span_s : 0;
  reregistrations += other.reregistrations;
  for (const auto& [k, m] : other.first_error) first_error.try_emplace(k, m);
  server_queue_us.Merge(other.server_queue_us);
  server_plan_us.Merge(other.server_plan_us);
  client_cpu_s += other.client_cpu_s;
}

absl::StatusOr<RunReport> RunLoad(Client& client, const std::vector<ReplayRequest>& requests,
                                  const RunOptions& options) {
  if (requests.empty() && !options.empty) {
    return absl::InvalidArgumentError("the replay holds no requests");
  }
  if (options.mode == RunOptions::Mode::kReplay && !(options.speed > 0)) {
    return absl::InvalidArgumentError("--speed must be > 0");
  }
  if (options.mode == RunOptions::Mode::kRate && !(options.rate > 0)) {
    return absl::InvalidArgumentError("--rate must be > 0");
  }
  if (options.mode == RunOptions::Mode::kClosed &&
      (options.concurrency < 1 || options.concurrency > 100000)) {
    return absl::InvalidArgumentError("--concurrency must be in [1, 100000]");
  }
  if (options.requests < 0 || options.duration_s < 0 || !std::isfinite(options.duration_s)) {
    return absl::InvalidArgumentError("--requests and --duration must be >= 0");
  }
  if (options.max_in_flight < 1) return absl::InvalidArgumentError("--max-in-flight must be >= 1");
  // Ping-only runs need no recorded request: a placeholder keeps the
  // indexing uniform.
  static const std::vector<ReplayRequest>* const kPlaceholder = new std::vector<ReplayRequest>(1);
  auto run =
      std::make_shared<LoadRun>(client, requests.empty() ? *kPlaceholder : requests, options);
  RunReport report = run->Run();
  // Completions may still hold `run` for an instant after they counted
  // themselves out; it stays alive through the shared_ptr they hold.
  return report;
}

nlohmann::ordered_json ReportJson(const RunReport& r) {
  nlohmann::ordered_json j;
  j["mode"] = r.mode;
  j["requests"] = r.sent;
  j["completed"] = r.completed;
  j["ok"] = r.ok;
  std::map<std::string, int64_t> errors;
  for (const auto& [name, n] : r.status) {
    if (name != "OK") errors[name] = n;
  }
  j["errors"] = CountsJson(errors);
  j["status"] = CountsJson(r.status);
  j["outcomes"] = CountsJson(r.outcomes);
  j["duration_s"] = Round(r.elapsed_s, 1e-4);
  j["throughput_rps"] = Round(r.throughput_rps(), 0.1);
  j["asked_rps"] = r.asked_rps > 0 ? nlohmann::ordered_json(Round(r.asked_rps, 0.1))
                                   : nlohmann::ordered_json(nullptr);
  j["achieved_rps"] = Round(r.achieved_rps(), 0.1);
  const Histogram& h = r.latency_ns;
  j["latency_us"] = {{"min", Us(h.min())},
                     {"p50", Us(h.Quantile(0.5))},
                     {"p90", Us(h.Quantile(0.9))},
                     {"p99", Us(h.Quantile(0.99))},
                     {"p999", Us(h.Quantile(0.999))},
                     {"max", Us(h.max())},
                     {"mean", Us(static_cast<uint64_t>(h.mean()))}};
  auto by_status = [](const std::map<std::string, Histogram>& m) {
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (const auto& [name, hist] : m) {
      out[name] = {{"count", hist.count()},
                   {"p50", Us(hist.Quantile(0.5))},
                   {"p99", Us(hist.Quantile(0.99))},
                   {"max", Us(hist.max())}};
    }
    return out;
  };
  j["latency_by_status_us"] = by_status(r.latency_by_status_ns);
  j["service_by_status_us"] = by_status(r.service_by_status_ns);
  if (r.send_lag_ns.count() > 0) {
    j["send_lag_us"] = {{"p50", Us(r.send_lag_ns.Quantile(0.5))},
                        {"p99", Us(r.send_lag_ns.Quantile(0.99))},
                        {"max", Us(r.send_lag_ns.max())}};
  }
  j["intended_span_s"] = Round(r.intended_span_s, 1e-4);
  j["send_span_s"] = Round(r.send_span_s, 1e-4);
  j["reregistrations"] = r.reregistrations;
  nlohmann::ordered_json first_error = nlohmann::ordered_json::object();
  for (const auto& [name, message] : r.first_error) first_error[name] = message;
  j["first_error"] = std::move(first_error);
  auto server_us = [](const Histogram& s) {
    return nlohmann::ordered_json{{"p50", s.Quantile(0.5)},
                                  {"p90", s.Quantile(0.9)},
                                  {"p99", s.Quantile(0.99)},
                                  {"mean", Round(s.mean(), 0.1)}};
  };
  if (r.server_plan_us.count() > 0) {
    j["server_queue_us"] = server_us(r.server_queue_us);
    j["server_plan_us"] = server_us(r.server_plan_us);
  }
  j["client_cpu_s"] = Round(r.client_cpu_s, 1e-3);
  j["client_cpu_us_per_request"] =
      r.completed > 0 ? Round(r.client_cpu_s * 1e6 / static_cast<double>(r.completed), 0.1) : 0;
  return j;
}

std::string ReportText(const RunReport& r) {
  auto join = [](const std::map<std::string, int64_t>& counts) {
    std::vector<std::string> parts;
    for (const auto& [name, n] : counts) parts.push_back(absl::StrCat(name, " ", n));
    return parts.empty() ? std::string("-") : absl::StrJoin(parts, ", ");
  };
  const Histogram& h = r.latency_ns;
  auto ms = [](uint64_t ns) { return static_cast<double>(ns) / 1e6; };
  std::string out;
  absl::StrAppendFormat(&out, "requests    %d (ok %d, errors %d) in %.3f s\n", r.sent, r.ok,
                        r.errors(), r.elapsed_s);
  absl::StrAppendFormat(&out, "throughput  %.1f req/s; sent at %.1f req/s", r.throughput_rps(),
                        r.achieved_rps());
  if (r.asked_rps > 0) absl::StrAppendFormat(&out, " (asked %.1f req/s)", r.asked_rps);
  out += "\n";
  absl::StrAppendFormat(&out,
                        "latency ms  min %.3f  p50 %.3f  p90 %.3f  p99 %.3f  p99.9 %.3f  max %.3f"
                        "  (histogram error < %.1f%%)\n",
                        ms(h.min()), ms(h.Quantile(0.5)), ms(h.Quantile(0.9)), ms(h.Quantile(0.99)),
                        ms(h.Quantile(0.999)), ms(h.max()), Histogram::kRelativeError * 100);
  // With more than one status, each one's own latencies (rejections are
  // usually much faster than accepted calls).
  if (r.latency_by_status_ns.size() > 1) {
    for (const auto& [name, hist] : r.latency_by_status_ns) {
      absl::StrAppendFormat(&out, "  %-20s %8d calls  p50 %.3f  p99 %.3f  max %.3f ms\n", name,
                            hist.count(), ms(hist.Quantile(0.5)), ms(hist.Quantile(0.99)),
                            ms(hist.max()));
      const auto service = r.service_by_status_ns.find(name);
      if (service != r.service_by_status_ns.end()) {
        const Histogram& sh = service->second;
        absl::StrAppendFormat(&out, "  %-20s from the actual send: p50 %.3f  p99 %.3f ms\n", "",
                              ms(sh.Quantile(0.5)), ms(sh.Quantile(0.99)));
      }
    }
  }
  if (r.send_lag_ns.count() > 0) {
    absl::StrAppendFormat(&out, "send lag ms p50 %.3f  p99 %.3f  max %.3f (behind schedule)\n",
                          ms(r.send_lag_ns.Quantile(0.5)), ms(r.send_lag_ns.Quantile(0.99)),
                          ms(r.send_lag_ns.max()));
  }
  if (r.server_plan_us.count() > 0) {
    absl::StrAppendFormat(
        &out, "server      plan us p50 %d  p99 %d  mean %.1f; queue us p50 %d  p99 %d\n",
        r.server_plan_us.Quantile(0.5), r.server_plan_us.Quantile(0.99), r.server_plan_us.mean(),
        r.server_queue_us.Quantile(0.5), r.server_queue_us.Quantile(0.99));
  }
  if (r.completed > 0) {
    absl::StrAppendFormat(&out, "client cpu  %.3f s (%.1f us per request, %.0f%% of one core)\n",
                          r.client_cpu_s, r.client_cpu_s * 1e6 / static_cast<double>(r.completed),
                          r.elapsed_s > 0 ? r.client_cpu_s * 100 / r.elapsed_s : 0.0);
  }
  absl::StrAppend(&out, "status      ", join(r.status), "\n");
  absl::StrAppend(&out, "outcomes    ", join(r.outcomes), "\n");
  if (r.reregistrations > 0) {
    absl::StrAppendFormat(&out, "re-registered maps after NOT_FOUND: %d\n", r.reregistrations);
  }
  return out;
}

}  // namespace dpnav::loadtest
