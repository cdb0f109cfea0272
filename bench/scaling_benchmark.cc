// Scaling benchmark: how map preparation and per-query cost grow with the
// number of raster cells.
//
// Three series, each prepared with PreparedMap::Create (inflate with radius 0,
// rasterise, thin, build the skeleton graph; the lazy visibility graph is
// built before the query benchmarks and not timed):
// - paper:  the paper world rect-230-s2026 (13 x 10 m, 230 obstacles) at
//           40, 20, 10 and 5 mm raster cells (325x250 .. 2600x2000), queried
//           with its 10 scenario queries. The visibility planner works on the
//           exact rectangles, so its cost does not depend on the raster: it is
//           the control line of this series.
// - random: generated n x n grids, n = 64, 128, ..., 1024: random axis-aligned
//           blocked squares of side 6..16 cells (std::mt19937 seeded with n)
//           placed until 20% of the cells are blocked; 20 queries between
//           random free cells of the largest 4-connected free region, at
//           least n/4 apart (same seed). Feature size is fixed, so the number
//           of obstacles grows with the cells.
// - movingai: MovingAI maps of those sizes from ../shared: room-64-64-8,
//           maze-128-128-2, den520d (256x257), AR0011SR (512), TheFrozenSea
//           (1024), with 50 queries spread evenly over their scenario files.
//
// Benchmarks:
//   Scale/Prepare/<series>/<label>           one PreparedMap::Create per
//                                            iteration (unit ms).
//   Scale/Query/<series>/<label>/<planner>   one Plan() per iteration, cycling
//                                            over the queries (unit us).
// Counters: cells (raster cells), raster_w/h, vertices/arcs (skeleton),
// vis_nodes; query benchmarks also median_us / p99_us over every timed
// iteration (steady clock around Plan()), failed (queries not OK),
// ratio_mean (length / the scenario's optimum, or / the visibility planner's
// exact length on the generated grids). Scenario queries are taken evenly
// spread over the file.
// Paper and MovingAI series are skipped when ../shared (or $DPNAV_SHARED_DIR)
// is absent. bench/plot_scaling.py turns the JSON output into scaling.svg.
//
//   build-bench/bench/scaling_benchmark --benchmark_repetitions=3
//       --benchmark_out=scaling.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/map.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;

std::string SharedDir() {
  if (const char* env = std::getenv("DPNAV_SHARED_DIR"); env && *env) {
    return fs::is_directory(env) ? std::string(env) : std::string();
  }
  const fs::path p = fs::path(DPNAV_SOURCE_DIR).parent_path() / "shared";
  return fs::is_directory(p / "maps") ? p.string() : std::string();
}

struct Query {
  Vec2 start, goal;
  double optimal = 0;  // 0 = unknown.
};

struct Case {
  Map map;
  double resolution = 0;  // Rectangle worlds; 0 = default.
  std::vector<Query> queries;
};

// Largest 4-connected free region of `g`, as cell indices.
std::vector<int> LargestRegion(const OccupancyGrid& g) {
  const int n = g.width * g.height;
  std::vector<int> label(n, -1), best, cur, stack;
  for (int s = 0; s < n; ++s) {
    if (g.blocked[s] || label[s] >= 0) continue;
    cur.clear();
    stack.assign(1, s);
    label[s] = s;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      cur.push_back(c);
      const int i = c % g.width, j = c / g.width;
      const int ni[4] = {i + 1, i - 1, i, i}, nj[4] = {j, j, j + 1, j - 1};
      for (int k = 0; k < 4; ++k) {
        if (g.Blocked(ni[k], nj[k])) continue;
        const int d = nj[k] * g.width + ni[k];
        if (label[d] < 0) {
          label[d] = s;
          stack.push_back(d);
        }
      }
    }
    if (cur.size() > best.size()) best.swap(cur);
  }
  return best;
}

// The generated grid of the "random" series (see the file comment).
Case RandomGrid(int n) {
  OccupancyGrid g;
  g.name = "random-" + std::to_string(n);
  g.width = g.height = n;
  g.blocked.assign(static_cast<size_t>(n) * n, 0);
  std::mt19937 rng(static_cast<unsigned>(n));
  const size_t target = static_cast<size_t>(0.2 * n * n);
  size_t blocked = 0;
  while (blocked < target) {
    const int side = 6 + static_cast<int>(rng() % 11);
    const int x0 = static_cast<int>(rng() % n), y0 = static_cast<int>(rng() % n);
    for (int y = y0; y < std::min(n, y0 + side); ++y) {
      for (int x = x0; x < std::min(n, x0 + side); ++x) {
        uint8_t& c = g.blocked[static_cast<size_t>(y) * n + x];
        blocked += c == 0;
        c = 1;
      }
    }
  }
  Case c;
  const std::vector<int> region = LargestRegion(g);
  const double min_dist = n / 4.0;
  for (int tries = 0; c.queries.size() < 20 && tries < 100000; ++tries) {
    const int a = region[rng() % region.size()], b = region[rng() % region.size()];
    const Vec2 s = g.CellCenter(a % n, a / n), t = g.CellCenter(b % n, b / n);
    if ((s - t).norm() < min_dist) continue;
    c.queries.push_back({s, t, 0});
  }
  c.map = std::move(g);
  return c;
}

// A map of ../shared with the first `limit` queries of its scenario file.
bool LoadShared(const std::string& map_path, const std::string& scen_path, size_t limit, Case* c) {
  auto map = ReadMapFile(map_path);
  auto format = MapFormatFromPath(map_path);
  auto scen = ReadScenarioFile(scen_path);
  if (!map.ok() || !format.ok() || !scen.ok()) {
    std::fprintf(stderr, "scaling_benchmark: skipping %s (cannot read it or %s)\n",
                 map_path.c_str(), scen_path.c_str());
    return false;
  }
  std::vector<OptimalEntry> optimal;
  if (*format == MapFormat::kMovingAi) {
    auto csv = ReadOptimalCsv(scen_path + ".optimal.csv");
    if (csv.ok()) optimal = *std::move(csv);
  }
  c->map = *std::move(map);
  // Evenly spread over the file: single-map scenario files are sorted by
  // length bucket, so the first queries would all be short.
  const size_t n = std::min(limit, scen->size());
  for (size_t q = 0; q < n; ++q) {
    const size_t k = q * scen->size() / n;
    const auto [s, g] = QueryPoints(*format, (*scen)[k]);
    double best = 0;
    if (*format != MapFormat::kMovingAi) {
      best = (*scen)[k].optimal;
    } else if (k < optimal.size()) {
      best = optimal[k].optimal;
    }
    c->queries.push_back({s, g, best});
  }
  return true;
}

void SetMapCounters(benchmark::State& state, const PreparedMap& p) {
  const PrepareStats& s = p.stats();
  state.counters["cells"] = static_cast<double>(s.raster_width) * s.raster_height;
  state.counters["raster_w"] = s.raster_width;
  state.counters["raster_h"] = s.raster_height;
  state.counters["vertices"] = static_cast<double>(s.skeleton_vertices);
  state.counters["arcs"] = static_cast<double>(s.skeleton_arcs);
}

void BM_Prepare(benchmark::State& state, const Case* c) {
  PrepareOptions options;
  options.raster_resolution = c->resolution;
  std::shared_ptr<const PreparedMap> prepared;
  for (auto _ : state) {
    auto p = PreparedMap::Create(c->map, options);
    if (!p.ok()) {
      state.SkipWithError(std::string(p.status().message()).c_str());
      return;
    }
    prepared = *std::move(p);
    benchmark::DoNotOptimize(prepared.get());
  }
  SetMapCounters(state, *prepared);
}

// Prepared once per case and shared by that case's query benchmarks.
const PreparedMap* PreparedFor(const Case* c, std::string* error) {
  static std::map<const Case*, std::shared_ptr<const PreparedMap>> cache;
  auto it = cache.find(c);
  if (it != cache.end()) return it->second.get();
  PrepareOptions options;
  options.raster_resolution = c->resolution;
  auto p = PreparedMap::Create(c->map, options);
  if (!p.ok()) {
    *error = std::string(p.status().message());
    return nullptr;
  }
  return (cache[c] = *std::move(p)).get();
}

void BM_Query(benchmark::State& state, const Case* c, PlannerKind planner) {
  std::string error;
  const PreparedMap* map = PreparedFor(c, &error);
  if (map == nullptr || c->queries.empty()) {
    state.SkipWithError(map == nullptr ? error.c_str() : "no queries");
    return;
  }
  auto request = [&](const Query& q) {
    PlanRequest r;
    r.start = q.start;
    r.goal = q.goal;
    r.planner = planner;
    return r;
  };
  // Untimed pass: builds the lazy visibility graph (and warms caches); gives
  // the failures and length ratios. Where the scenario has no optimum (the
  // generated grids) the exact visibility planner's length is the optimum.
  int failed = 0, rated = 0;
  double ratio_sum = 0;
  for (const Query& q : c->queries) {
    const PlanResult r = Plan(*map, request(q));
    double optimal = q.optimal;
    if (optimal <= 0) {
      PlanRequest exact = request(q);
      exact.planner = PlannerKind::kVisibility;
      const PlanResult e = Plan(*map, exact);
      if (e.ok()) optimal = e.length;
    }
    if (!r.ok()) {
      ++failed;
    } else if (optimal > 0) {
      ratio_sum += r.length / optimal;
      ++rated;
    }
  }
  std::vector<double> us;
  size_t next = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = Plan(*map, request(c->queries[next]));
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.length);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    next = (next + 1) % c->queries.size();
  }
  std::sort(us.begin(), us.end());
  SetMapCounters(state, *map);
  state.counters["vis_nodes"] =
      map->visibility_built() ? static_cast<double>(map->visibility_if_built()->num_nodes()) : 0;
  state.counters["queries"] = static_cast<double>(c->queries.size());
  state.counters["failed"] = failed;
  state.counters["ratio_mean"] = rated > 0 ? ratio_sum / rated : 0;
  state.counters["median_us"] = us.empty() ? 0 : us[us.size() / 2];
  state.counters["p99_us"] = us.empty() ? 0 : us[std::min(us.size() - 1, us.size() * 99 / 100)];
}

// Cases live for the whole run (benchmarks hold pointers to them).
std::vector<std::unique_ptr<Case>>& Cases() {
  static auto* cases = new std::vector<std::unique_ptr<Case>>();
  return *cases;
}

void RegisterCase(const std::string& series, const std::string& label, Case c) {
  Cases().push_back(std::make_unique<Case>(std::move(c)));
  const Case* p = Cases().back().get();
  benchmark::RegisterBenchmark(("Scale/Prepare/" + series + "/" + label).c_str(), BM_Prepare, p)
      ->Unit(benchmark::kMillisecond);
  for (PlannerKind k : {PlannerKind::kDpPlus, PlannerKind::kSkeleton, PlannerKind::kVisibility}) {
    const std::string name =
        "Scale/Query/" + series + "/" + label + "/" + std::string(PlannerKindName(k));
    benchmark::RegisterBenchmark(name.c_str(), BM_Query, p, k)->Unit(benchmark::kMicrosecond);
  }
}

void RegisterAll() {
  const std::string shared = SharedDir();
  if (shared.empty()) {
    std::fprintf(stderr,
                 "scaling_benchmark: ../shared is absent: paper and movingai series skipped\n");
  } else {
    Case base;
    if (LoadShared(shared + "/worlds/paper/rect-230-s2026.json",
                   shared + "/worlds/paper/rect-230-s2026.scen", 10, &base)) {
      for (int mm : {40, 20, 10, 5}) {
        Case c = base;
        c.resolution = mm;
        RegisterCase("paper", "rect-230-" + std::to_string(mm) + "mm", std::move(c));
      }
    }
    const std::pair<const char*, const char*> movingai[] = {
        {"room-64-64-8", "room-64-64-8-random-1.scen"},
        {"maze-128-128-2", "maze-128-128-2-random-1.scen"},
        {"den520d", "den520d-random-1.scen"},
        {"AR0011SR", "AR0011SR.map.scen"},
        {"TheFrozenSea", "TheFrozenSea.map.scen"},
    };
    for (const auto& [name, scen] : movingai) {
      Case c;
      const std::string dir = shared + "/maps/movingai/";
      if (LoadShared(dir + name + ".map", dir + scen, 50, &c)) {
        RegisterCase("movingai", name, std::move(c));
      }
    }
  }
  for (int n = 64; n <= 1024; n *= 2) {
    RegisterCase("random", "random-" + std::to_string(n), RandomGrid(n));
  }
}

}  // namespace
}  // namespace dpnav

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  dpnav::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
