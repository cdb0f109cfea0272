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
//
// Quality mode (no Google Benchmark run): every paper world and every
// MovingAI scenario file, the first N queries each, all four planners
// interleaved query by query (so load hits them alike); per file and
// planner: queries, paths found, paths the checker rejects, mean and max
// length / optimum, median and p99 time per query (each query timed
// `reps` times, the fastest kept), and the median time over visibility's
// on the same file. A markdown table on stdout.
//
//   build-*/bench/planner_benchmark --quality [--limit=200] [--reps=3]
//       [--planners=dp_plus,dp,skeleton,visibility] [--only=SUBSTRING] [--spread]
//
// --spread takes the `limit` queries spread evenly over the file (index
// i * n / limit, i < limit) instead of the first ones: single-map scenario
// files are sorted by length, so the first queries are the shortest.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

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

// --- Quality mode ------------------------------------------------------

struct QualityArgs {
  size_t limit = 200;
  int reps = 3;
  std::vector<PlannerKind> planners = {PlannerKind::kDpPlus, PlannerKind::kDp,
                                       PlannerKind::kSkeleton, PlannerKind::kVisibility};
  std::string only;
  bool spread = false;
};

// Scenario indices to plan: the first `limit`, or `limit` spread evenly.
std::vector<size_t> QueryIndices(size_t n, size_t limit, bool spread) {
  std::vector<size_t> idx;
  for (size_t i = 0; i < n && i < limit; ++i)
    idx.push_back(spread && limit < n ? i * n / limit : i);
  return idx;
}

struct Tally {
  int queries = 0, found = 0, invalid = 0, below_optimum = 0;
  int exact = 0, exact_above_optimum = 0;  // PlanResult::exact, and wrongly so.
  double sum = 0, max = 0;
  std::vector<double> us;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// The file's table rows, one per planner (stdout), and how many paths each
// planner claimed exact (stderr).
void PrintTallies(const std::string& name, const QualityArgs& args,
                  const std::vector<Tally>& tally) {
  double vis_median = 0;
  for (size_t p = 0; p < args.planners.size(); ++p) {
    if (args.planners[p] == PlannerKind::kVisibility) vis_median = Percentile(tally[p].us, 0.5);
  }
  for (size_t p = 0; p < args.planners.size(); ++p) {
    const Tally& t = tally[p];
    const double median = Percentile(t.us, 0.5);
    std::printf("| %s | %s | %d | %d | %d | %.5f | %.4f | %.1f | %.1f | %s |\n", name.c_str(),
                std::string(PlannerKindName(args.planners[p])).c_str(), t.queries, t.found,
                t.invalid + t.below_optimum, t.found > 0 ? t.sum / t.found : 0.0, t.max, median,
                Percentile(t.us, 0.99),
                vis_median > 0 ? (std::to_string(median / vis_median).substr(0, 5)).c_str() : "-");
  }
  std::fflush(stdout);
  for (size_t p = 0; p < args.planners.size(); ++p) {
    std::fprintf(stderr, "%s: %s claimed exact on %d of %d paths, %d of them above the optimum\n",
                 name.c_str(), std::string(PlannerKindName(args.planners[p])).c_str(),
                 tally[p].exact, tally[p].found, tally[p].exact_above_optimum);
  }
}

// One scenario file: all planners, query by query. Returns false when the
// files cannot be read.
bool QualityFile(const std::string& name, const std::string& map_path, const std::string& scen_path,
                 const QualityArgs& args) {
  auto map = ReadMapFile(map_path);
  auto format = MapFormatFromPath(map_path);
  auto scen = ReadScenarioFile(scen_path);
  if (!map.ok() || !format.ok() || !scen.ok()) {
    std::fprintf(stderr, "skipping %s: cannot read it\n", name.c_str());
    return false;
  }
  std::vector<OptimalEntry> optimal;
  if (*format == MapFormat::kMovingAi) {
    auto csv = ReadOptimalCsv(scen_path + ".optimal.csv");
    if (!csv.ok()) {
      std::fprintf(stderr, "skipping %s: no optimal.csv\n", name.c_str());
      return false;
    }
    optimal = *std::move(csv);
  }
  auto prepared = PreparedMap::Create(*map, PrepareOptions{});
  if (!prepared.ok()) {
    std::fprintf(stderr, "skipping %s: %s\n", name.c_str(),
                 std::string(prepared.status().message()).c_str());
    return false;
  }
  const PreparedMap& pm = **prepared;
  // The lazily built graphs are per-map preparation, not per-query work.
  const auto tv = std::chrono::steady_clock::now();
  (void)pm.visibility();
  (void)pm.refinement_visibility();
  const double vis_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - tv).count();
  std::vector<Tally> tally(args.planners.size());
  for (const size_t k : QueryIndices(scen->size(), args.limit, args.spread)) {
    const auto [s, g] = QueryPoints(*format, (*scen)[k]);
    const double best = *format == MapFormat::kMovingAi ? optimal[k].optimal : (*scen)[k].optimal;
    for (size_t p = 0; p < args.planners.size(); ++p) {
      PlanRequest req;
      req.start = s;
      req.goal = g;
      req.planner = args.planners[p];
      PlanResult r;
      double fastest = INFINITY;
      for (int rep = 0; rep < args.reps; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        r = Plan(pm, req);
        fastest = std::min(fastest, std::chrono::duration<double, std::micro>(
                                        std::chrono::steady_clock::now() - t0)
                                        .count());
      }
      Tally& t = tally[p];
      ++t.queries;
      t.us.push_back(fastest);
      if (!r.ok()) continue;
      ++t.found;
      t.exact += r.exact;
      if (r.path.front() != s || r.path.back() != g || !pm.checker().PathFree(r.path)) {
        ++t.invalid;
      }
      if (best > 0) {
        const double ratio = r.length / best;
        if (ratio < 1 - 1e-7) ++t.below_optimum;
        if (r.exact && ratio > 1 + 1e-7) ++t.exact_above_optimum;
        t.sum += ratio;
        t.max = std::max(t.max, ratio);
      }
    }
  }
  PrintTallies(name, args, tally);
  const PrepareStats st = pm.stats();  // prepare_ms includes the corner graph once built.
  std::fprintf(stderr,
               "%s: prepare %.1f ms without the visibility graph, visibility graph %.1f ms\n",
               name.c_str(), st.prepare_ms - st.corner_graph_ms, vis_ms);
  return true;
}

int RunQuality(const QualityArgs& args) {
  const std::string dir = SharedDir();
  if (dir.empty()) {
    std::fprintf(stderr, "../shared is absent (set DPNAV_SHARED_DIR)\n");
    return 1;
  }
  struct File {
    std::string name, map, scen;
  };
  std::vector<File> files;
  namespace fs = std::filesystem;
  std::vector<fs::path> paper, movingai;
  for (const auto& e : fs::directory_iterator(dir + "/worlds/paper")) {
    if (e.path().extension() == ".scen") paper.push_back(e.path());
  }
  for (const auto& e : fs::directory_iterator(dir + "/maps/movingai")) {
    if (e.path().extension() == ".scen") movingai.push_back(e.path());
  }
  std::sort(paper.begin(), paper.end());
  std::sort(movingai.begin(), movingai.end());
  for (const fs::path& scen : paper) {
    fs::path map = scen;
    map.replace_extension(".json");
    files.push_back({scen.stem().string(), map.string(), scen.string()});
  }
  for (const fs::path& scen : movingai) {
    const std::string base = scen.filename().string();
    std::string map;
    for (const char* suffix : {".map.scen", "-random-1.scen", "-even-1.scen"}) {
      const size_t n = std::strlen(suffix);
      if (map.empty() && base.size() > n && base.compare(base.size() - n, n, suffix) == 0) {
        map = base.substr(0, base.size() - n) + ".map";
      }
    }
    if (map.empty()) continue;
    files.push_back(
        {base.substr(0, base.size() - 5), (scen.parent_path() / map).string(), scen.string()});
  }
  std::printf(
      "| scenario file | planner | queries | found | invalid | mean len/opt | max len/opt | "
      "median us | p99 us | median / visibility "
      "|\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const File& f : files) {
    if (!args.only.empty() && f.name.find(args.only) == std::string::npos) continue;
    QualityFile(f.name, f.map, f.scen, args);
  }
  return 0;
}

// Parses the quality flags; false when --quality is absent.
bool ParseQuality(int argc, char** argv, QualityArgs* args, bool* bad) {
  bool quality = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag, std::string* out) {
      const std::string f = std::string(flag) + "=";
      if (a.compare(0, f.size(), f) != 0) return false;
      *out = a.substr(f.size());
      return true;
    };
    std::string v;
    if (a == "--quality") {
      quality = true;
    } else if (value("--limit", &v)) {
      args->limit = static_cast<size_t>(std::atol(v.c_str()));
    } else if (value("--reps", &v)) {
      args->reps = std::max(1, std::atoi(v.c_str()));
    } else if (value("--only", &v)) {
      args->only = v;
    } else if (a == "--spread") {
      args->spread = true;
    } else if (value("--planners", &v)) {
      args->planners.clear();
      size_t at = 0;
      while (at <= v.size()) {
        const size_t comma = std::min(v.find(',', at), v.size());
        auto kind = ParsePlannerKind(v.substr(at, comma - at));
        if (!kind.ok()) {
          std::fprintf(stderr, "%s\n", std::string(kind.status().message()).c_str());
          *bad = true;
          return true;
        }
        args->planners.push_back(*kind);
        at = comma + 1;
      }
    } else if (quality) {
      std::fprintf(stderr, "unknown flag %s\n", a.c_str());
      *bad = true;
    }
  }
  return quality;
}

}  // namespace
}  // namespace dpnav

int main(int argc, char** argv) {
  {
    dpnav::QualityArgs args;
    bool bad = false;
    if (dpnav::ParseQuality(argc, argv, &args, &bad)) return bad ? 2 : dpnav::RunQuality(args);
  }
  dpnav::Register();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
