// Map updates during a load run (see updates.h).
#include "client/loadtest/updates.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <utility>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/time.h"

namespace dpnav::loadtest {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kBoxSideFraction = 0.03;
constexpr int kGridCandidates = 16;
constexpr size_t kMaxMidpointCandidates = 64;
// Each block cycle moves the box by this fraction of its width, plus a
// run's own salt of up to kSalts steps of kShiftPerSalt (together less than
// one cycle's step), so no two cycles of any runs block the same box.
constexpr double kShiftPerCycle = 1e-3;
constexpr int kSalts = 10000;
constexpr double kShiftPerSalt = 1e-7;
constexpr absl::Duration kUpdateTimeout = absl::Seconds(30);

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

std::string StatusName(absl::StatusCode code) {
  std::string name = absl::StatusCodeToString(code);
  return name.empty() ? absl::StrCat("CODE_", static_cast<int>(code)) : name;
}

v1::Rectangle Square(double cx, double cy, double side) {
  v1::Rectangle r;
  r.set_min_x(cx - side / 2);
  r.set_min_y(cy - side / 2);
  r.set_max_x(cx + side / 2);
  r.set_max_y(cy + side / 2);
  return r;
}

double DistanceToBox(const v1::Point& p, const v1::Rectangle& b) {
  const double dx = std::max({b.min_x() - p.x(), 0.0, p.x() - b.max_x()});
  const double dy = std::max({b.min_y() - p.y(), 0.0, p.y() - b.max_y()});
  return std::hypot(dx, dy);
}

bool Inside(const v1::Rectangle& b, const v1::MapInfo& info) {
  return b.min_x() >= info.min_x() && b.min_y() >= info.min_y() && b.max_x() <= info.max_x() &&
         b.max_y() <= info.max_y();
}

// The box's outline and both diagonals are free on the map.
absl::StatusOr<bool> BoxFree(Client& client, const std::string& map_id, const v1::Rectangle& b) {
  v1::ValidatePathRequest request;
  request.set_map_id(map_id);
  const double xs[] = {b.min_x(), b.max_x(), b.max_x(), b.min_x(),
                       b.min_x(), b.max_x(), b.max_x(), b.min_x()};
  const double ys[] = {b.min_y(), b.min_y(), b.max_y(), b.max_y(),
                       b.min_y(), b.max_y(), b.min_y(), b.max_y()};
  for (int i = 0; i < 8; ++i) {
    v1::Point* p = request.add_path();
    p->set_x(xs[i]);
    p->set_y(ys[i]);
  }
  auto r = client.ValidatePath(request);
  if (!r.ok()) return r.status();
  return r->valid();
}

}  // namespace

absl::StatusOr<v1::Rectangle> ParseUpdateBox(const std::string& text) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  double v[4];
  bool good = parts.size() == 4;
  for (size_t i = 0; good && i < 4; ++i) {
    good = absl::SimpleAtod(absl::StripAsciiWhitespace(parts[i]), &v[i]) && std::isfinite(v[i]);
  }
  if (!good || !(v[0] < v[2]) || !(v[1] < v[3])) {
    return absl::InvalidArgumentError(
        "--update-box must be X0,Y0,X1,Y1: four finite numbers with X0 < X1 and Y0 < Y1");
  }
  v1::Rectangle box;
  box.set_min_x(v[0]);
  box.set_min_y(v[1]);
  box.set_max_x(v[2]);
  box.set_max_y(v[3]);
  return box;
}

absl::Status CheckBoxMeetsMap(const v1::Rectangle& box, const v1::MapInfo& info) {
  if (box.max_x() <= info.min_x() || box.min_x() >= info.max_x() || box.max_y() <= info.min_y() ||
      box.min_y() >= info.max_y()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "--update-box [%g, %g] x [%g, %g] does not meet the map [%g, %g] x [%g, %g]", box.min_x(),
        box.max_x(), box.min_y(), box.max_y(), info.min_x(), info.max_x(), info.min_y(),
        info.max_y()));
  }
  return absl::OkStatus();
}

absl::StatusOr<v1::Rectangle> ChooseUpdateBox(Client& client, const v1::MapInfo& info,
                                              const std::vector<ReplayRequest>& requests) {
  const double w = info.max_x() - info.min_x();
  const double h = info.max_y() - info.min_y();
  const double side = kBoxSideFraction * std::min(w, h);
  if (!(side > 0)) return absl::NotFoundError("the map has no area for an update box");
  std::vector<v1::Point> ends;
  std::vector<std::pair<double, double>> centres;
  for (const ReplayRequest& r : requests) {
    if (!r.plan_path || r.plan_path->map_id() != info.map_id()) continue;
    const v1::Point& s = r.plan_path->start();
    const v1::Point& g = r.plan_path->goal();
    ends.push_back(s);
    ends.push_back(g);
    if (centres.size() < kMaxMidpointCandidates) {
      centres.emplace_back((s.x() + g.x()) / 2, (s.y() + g.y()) / 2);
    }
  }
  for (int i = 0; i < kGridCandidates; ++i) {
    for (int j = 0; j < kGridCandidates; ++j) {
      centres.emplace_back(info.min_x() + w * (i + 0.5) / kGridCandidates,
                           info.min_y() + h * (j + 0.5) / kGridCandidates);
    }
  }
  // The largest square that fits: 3% of the smaller side, then halved twice
  // (a long replay leaves few big squares clear of its starts and goals).
  for (double fit = side; fit > side / 5; fit /= 2) {
    const double margin = fit / 4 + info.options().robot_radius();
    for (const auto& [cx, cy] : centres) {
      const v1::Rectangle box = Square(cx, cy, fit);
      if (!Inside(box, info)) continue;
      bool far = true;
      for (size_t i = 0; far && i < ends.size(); ++i) far = DistanceToBox(ends[i], box) >= margin;
      if (!far) continue;
      auto free = BoxFree(client, info.map_id(), box);
      if (!free.ok()) return free.status();
      if (*free) return box;
    }
  }
  return absl::NotFoundError(
      "found no free update box away from the replay's starts and goals; give --update-box");
}

MapUpdater::MapUpdater(LiveMapClient& live, std::string base_id, v1::Rectangle box, double every_ms)
    : live_(live),
      base_id_(std::move(base_id)),
      box_(std::move(box)),
      every_ms_(every_ms),
      salt_(static_cast<int>(std::random_device()() % kSalts)) {
  absl::MutexLock lock(&mu_);
  latest_id_ = base_id_;
  report_.every_ms = every_ms_;
  report_.box = box_;
  report_.base_id = base_id_;
}

MapUpdater::~MapUpdater() { Stop(); }

void MapUpdater::Start() {
  {
    absl::MutexLock lock(&mu_);
    started_ns_ = NowNs();
  }
  thread_ = std::thread([this] { Loop(); });
}

void MapUpdater::Stop() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  if (thread_.joinable()) thread_.join();
  absl::MutexLock lock(&mu_);
  if (started_ns_ > 0 && report_.span_s == 0) report_.span_s = (NowNs() - started_ns_) / 1e9;
}

std::string MapUpdater::LatestId() const {
  absl::MutexLock lock(&mu_);
  return latest_id_;
}

void MapUpdater::CountPlan(int64_t sent_mark, bool on_version, const std::string& key,
                           uint64_t latency_ns) {
  const bool during = sent_mark % 2 == 1 || WindowMark() != sent_mark;
  absl::MutexLock lock(&mu_);
  ++(on_version ? report_.plans_on_version : report_.plans_on_base);
  ++(during ? report_.plans_during : report_.plans_outside)[key];
  (during ? report_.plan_latency_during_ns : report_.plan_latency_outside_ns).Record(latency_ns);
}

UpdateReport MapUpdater::Report() const {
  absl::MutexLock lock(&mu_);
  UpdateReport r = report_;
  r.last_id = latest_id_;
  return r;
}

void MapUpdater::Loop() {
  const Clock::time_point t0 = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double, std::milli>(every_ms_));
  for (int64_t k = 0;; ++k) {
    // The first update one period after the start: k + 1 periods in.
    const Clock::time_point at = t0 + period * (k + 1);
    {
      absl::MutexLock lock(&mu_);
      const absl::Duration wait = absl::FromChrono(at - Clock::now());
      if (mu_.AwaitWithTimeout(absl::Condition(&stop_), wait)) return;
      if (Clock::now() - at > period) ++report_.late;
    }
    UpdateOnce(k);
  }
}

void MapUpdater::UpdateOnce(int64_t k) {
  v1::UpdateMapRequest request;
  request.set_map_id(LatestId());
  // Update k blocks (even k) or clears (odd k) the box of cycle k / 2.
  v1::Rectangle box = box_;
  const double shift = (kShiftPerCycle * static_cast<double>(k / 2) + kShiftPerSalt * salt_) *
                       (box.max_x() - box.min_x());
  box.set_min_x(box.min_x() + shift);
  box.set_max_x(box.max_x() + shift);
  *(k % 2 == 0 ? request.add_block() : request.add_clear()) = box;
  CallOptions call;
  call.timeout = kUpdateTimeout;
  window_.fetch_add(1, std::memory_order_acq_rel);
  const int64_t start = NowNs();
  absl::StatusOr<v1::UpdateMapResponse> r = live_.UpdateMap(request, call);
  const int64_t end = NowNs();
  window_.fetch_add(1, std::memory_order_acq_rel);
  absl::MutexLock lock(&mu_);
  ++report_.count;
  report_.latency_ns.Record(static_cast<uint64_t>(std::max<int64_t>(0, end - start)));
  if (!r.ok()) {
    const std::string name = StatusName(r.status().code());
    ++report_.errors[name];
    report_.first_error.try_emplace(name, std::string(r.status().message()));
    return;
  }
  ++report_.ok;
  ++(r->already_registered() ? report_.already_registered : report_.new_versions);
  latest_id_ = r->map_id();
}

nlohmann::ordered_json UpdatesJson(const UpdateReport& r) {
  auto counts = [](const std::map<std::string, int64_t>& m) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [k, v] : m) j[k] = v;
    return j;
  };
  auto us = [](uint64_t ns) { return std::round(static_cast<double>(ns) / 100.0) / 10.0; };
  nlohmann::ordered_json j;
  j["every_ms"] = r.every_ms;
  j["box"] = {{"min_x", r.box.min_x()},
              {"min_y", r.box.min_y()},
              {"max_x", r.box.max_x()},
              {"max_y", r.box.max_y()}};
  j["base_id"] = r.base_id;
  j["last_id"] = r.last_id;
  j["count"] = r.count;
  j["ok"] = r.ok;
  j["errors"] = counts(r.errors);
  nlohmann::ordered_json first = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r.first_error) first[k] = v;
  j["first_error"] = std::move(first);
  j["new_versions"] = r.new_versions;
  j["already_registered"] = r.already_registered;
  j["late"] = r.late;
  auto latency = [&us](const Histogram& h) {
    return nlohmann::ordered_json{{"count", h.count()},
                                  {"p50", us(h.Quantile(0.5))},
                                  {"p99", us(h.Quantile(0.99))},
                                  {"max", us(h.max())}};
  };
  j["latency_us"] = latency(r.latency_ns);
  j["span_s"] = std::round(r.span_s * 1e4) / 1e4;
  j["plans_on_version"] = r.plans_on_version;
  j["plans_on_base"] = r.plans_on_base;
  j["plans_during_update"] = counts(r.plans_during);
  j["plans_outside_update"] = counts(r.plans_outside);
  j["plan_latency_during_update_us"] = latency(r.plan_latency_during_ns);
  j["plan_latency_outside_update_us"] = latency(r.plan_latency_outside_ns);
  return j;
}

std::string UpdatesText(const UpdateReport& r) {
  auto join = [](const std::map<std::string, int64_t>& counts) {
    std::vector<std::string> parts;
    for (const auto& [name, n] : counts) parts.push_back(absl::StrCat(name, " ", n));
    return parts.empty() ? std::string("-") : absl::StrJoin(parts, ", ");
  };
  auto ms = [](uint64_t ns) { return static_cast<double>(ns) / 1e6; };
  std::string out;
  absl::StrAppendFormat(
      &out, "updates     every %g ms, box [%g, %g] x [%g, %g]: %d sent in %.3f s\n", r.every_ms,
      r.box.min_x(), r.box.max_x(), r.box.min_y(), r.box.max_y(), r.count, r.span_s);
  absl::StrAppendFormat(&out,
                        "            ok %d (new versions %d, already registered %d), late %d, "
                        "errors %s\n",
                        r.ok, r.new_versions, r.already_registered, r.late, join(r.errors));
  absl::StrAppendFormat(&out, "update ms   p50 %.3f  p99 %.3f  max %.3f\n",
                        ms(r.latency_ns.Quantile(0.5)), ms(r.latency_ns.Quantile(0.99)),
                        ms(r.latency_ns.max()));
  absl::StrAppendFormat(&out, "plans       on a version %d, on the base map %d\n",
                        r.plans_on_version, r.plans_on_base);
  auto plans = [&](const char* label, const std::map<std::string, int64_t>& counts,
                   const Histogram& h) {
    absl::StrAppendFormat(&out, "  %-17s %s; latency ms p50 %.3f  p99 %.3f  max %.3f\n", label,
                          join(counts), ms(h.Quantile(0.5)), ms(h.Quantile(0.99)), ms(h.max()));
  };
  plans("during an update", r.plans_during, r.plan_latency_during_ns);
  plans("outside updates", r.plans_outside, r.plan_latency_outside_ns);
  return out;
}

}  // namespace dpnav::loadtest
