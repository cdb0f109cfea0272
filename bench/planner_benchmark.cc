// Per-query planning time of dp_plus, dp, skeleton and visibility on the
// paper worlds (5 and 230 obstacles) and on den520d, with the length ratio to
// the exact optimum beside each (counters ratio_mean / ratio_max), and the
// per-query median and p99 of the planner's own timing (median_us, p99_us).
//
// Each benchmark iteration plans one query of the scenario file (cycling),
// on a map prepared once. Needs ../shared (or $DPNAV_SHARED_DIR); skipped
// when it is absent.
//
//   build-*/bench/planner_benchmark --benchmark_filter=rect-230
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/map_io.h"
#include "core/planner.h"
#include "core/prepared_map.h"
#include "core/scenario.h"

namespace dpnav {
namespace {

std::string SharedDir() {
  if (const char* env = std::getenv("DPNAV_SHARED_DIR")) return env;
  const std::filesystem::path p = std::filesystem::path(DPNAV_SOURCE_DIR) / ".." / "shared";
  return std::filesystem::exists(p) ? p.lexically_normal().string() : "";
}

struct Query {
  Vec2 start, goal;
  double optimal = 0;
};

struct Workload {
  std::shared_ptr<const PreparedMap> map;
  std::vector<Query> queries;
  std::string error;
};

// Loads and prepares a map with its first `limit` queries (once per map).
const Workload& Load(const std::string& map_rel, const std::string& scen_rel, size_t limit) {
  static std::map<std::string, Workload> cache;
  auto it = cache.find(map_rel + "|" + scen_rel);
  if (it != cache.end()) return it->second;
  Workload& w = cache[map_rel + "|" + scen_rel];
  const std::string dir = SharedDir();
  if (dir.empty()) {
    w.error = "../shared is absent; skipping";
    return w;
  }
  const std::string map_path = dir + "/" + map_rel, scen_path = dir + "/" + scen_rel;
  auto map = ReadMapFile(map_path);
  auto format = MapFormatFromPath(map_path);
  auto scen = ReadScenarioFile(scen_path);
  if (!map.ok() || !format.ok() || !scen.ok()) {
    w.error = "cannot read " + map_path + " or " + scen_path;
    return w;
  }
  std::vector<OptimalEntry> optimal;
  if (*format == MapFormat::kMovingAi) {
    auto csv = ReadOptimalCsv(scen_path + ".optimal.csv");
    if (!csv.ok()) {
      w.error = "cannot read " + scen_path + ".optimal.csv";
      return w;
    }
    optimal = *std::move(csv);
  }
  auto prepared = PreparedMap::Create(*map, PrepareOptions{});
  if (!prepared.ok()) {
    w.error = std::string(prepared.status().message());
    return w;
  }
  w.map = *std::move(prepared);
  for (size_t k = 0; k < scen->size() && k < limit; ++k) {
    const auto [s, g] = QueryPoints(*format, (*scen)[k]);
    const double best = *format == MapFormat::kMovingAi ? optimal[k].optimal : (*scen)[k].optimal;
    w.queries.push_back({s, g, best});
  }
  return w;
}

void BM_Plan(benchmark::State& state, const std::string& map_rel, const std::string& scen_rel,
             size_t limit, PlannerKind planner) {
  const Workload& w = Load(map_rel, scen_rel, limit);
  if (!w.error.empty() || w.queries.empty()) {
    state.SkipWithError(w.error.empty() ? "no queries" : w.error.c_str());
    return;
  }
  auto request = [&](const Query& q) {
    PlanRequest r;
    r.start = q.start;
    r.goal = q.goal;
    r.planner = planner;
    return r;
  };
  // One untimed pass: builds the lazy visibility graph, and gives the
  // length ratios and the per-query times of the planner's own clock.
  double ratio_sum = 0, ratio_max = 0;
  int ok = 0, failed = 0;
  std::vector<double> us;
  for (const Query& q : w.queries) {
    const PlanResult r = Plan(*w.map, request(q));
    if (!r.ok()) {
      ++failed;
      continue;
    }
    ++ok;
    us.push_back(r.total_us);
    if (q.optimal > 0) {
      const double ratio = r.length / q.optimal;
      ratio_sum += ratio;
      ratio_max = std::max(ratio_max, ratio);
    }
  }
  size_t next = 0;
  for (auto _ : state) {
    const PlanResult r = Plan(*w.map, request(w.queries[next]));
    benchmark::DoNotOptimize(r.length);
    next = (next + 1) % w.queries.size();
  }
  std::sort(us.begin(), us.end());
  state.counters["ratio_mean"] = ok > 0 ? ratio_sum / ok : 0;
  state.counters["ratio_max"] = ratio_max;
  state.counters["failed"] = failed;
  state.counters["median_us"] = us.empty() ? 0 : us[us.size() / 2];
  state.counters["p99_us"] = us.empty() ? 0 : us[std::min(us.size() - 1, us.size() * 99 / 100)];
}

void Register() {
  struct Case {
    const char* name;
    const char* map;
    const char* scen;
    size_t limit;
  };
  const Case cases[] = {
      {"rect-005", "worlds/paper/rect-005-s2026.json", "worlds/paper/rect-005-s2026.scen", 10},
      {"rect-230", "worlds/paper/rect-230-s2026.json", "worlds/paper/rect-230-s2026.scen", 10},
      {"den520d", "maps/movingai/den520d.map", "maps/movingai/den520d-random-1.scen", 200},
  };
  const PlannerKind planners[] = {PlannerKind::kDpPlus, PlannerKind::kDp, PlannerKind::kSkeleton,
                                  PlannerKind::kVisibility};
  for (const Case& c : cases) {
    for (PlannerKind p : planners) {
      const std::string name =
          std::string("BM_Plan/") + c.name + "/" + std::string(PlannerKindName(p));
      benchmark::RegisterBenchmark(name.c_str(), BM_Plan, std::string(c.map), std::string(c.scen),
                                   c.limit, p)
          ->Unit(benchmark::kMicrosecond);
    }
  }
}

}  // namespace
}  // namespace dpnav

int main(int argc, char** argv) {
  dpnav::Register();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
