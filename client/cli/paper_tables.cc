// dpnav paper-tables: the paper's Tables 1 (path length) and 2 (computation
// time) on a folder of rectangle worlds (rect-NNN-*.json, each with its .scen),
// as Markdown on stdout. Progress and errors go to stderr.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "client/cli/args.h"
#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/map_loading.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace dpnav::cli {
namespace {

namespace fs = std::filesystem;

constexpr absl::string_view kName = "paper-tables";

const std::vector<FlagSpec>& Specs() {
  static const auto* specs = new std::vector<FlagSpec>{
      {"worlds", "DIR", "folder of rect-NNN-*.json worlds, each with its .scen"},
      {"window", "W", "dp's window (default 3, the paper's)"},
      {"cell", "C", "dp's cell size in world units (default 100, the paper's mm)"},
      {"repeat", "N", "time each query N times and keep the fastest (default 5)"},
  };
  return *specs;
}

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: dpnav paper-tables --worlds DIR [--window W] [--cell C] [--repeat N]\n%s",
               FlagHelp(Specs()).c_str());
}

// The methods in the paper's column order.
constexpr PlannerKind kMethods[] = {PlannerKind::kVisibility, PlannerKind::kSkeleton,
                                    PlannerKind::kDp, PlannerKind::kDpPlus};
constexpr int kNumMethods = 4;
constexpr const char* kMethodTitle[] = {"V-graph", "S-graph", "dp (paper)", "dp_plus"};

struct WorldResult {
  int obstacles = 0;
  std::string name;
  size_t queries = 0;
  size_t counted = 0;  // Queries every method answered OK.
  double mean_length[kNumMethods] = {};
  double mean_ms[kNumMethods] = {};
  double mean_optimal = 0;  // The .scen's optimum over the counted queries.
  double prepare_ms = 0;
  double visibility_ms = 0;
  std::vector<std::string> failures;
};

struct WorldFile {
  int obstacles;
  fs::path json;
  fs::path scen;
};

// The obstacle count N of a file named rect-N-*.json (N of 1 to 6 digits), or -1.
// A hand-written match rather than std::regex: <regex> trips GCC 12's
// -Wmaybe-uninitialized (a false positive, fatal with -Werror) under ASan.
int WorldObstacles(absl::string_view file) {
  if (!absl::ConsumePrefix(&file, "rect-") || !absl::ConsumeSuffix(&file, ".json")) return -1;
  size_t digits = 0;
  while (digits < file.size() && absl::ascii_isdigit(static_cast<unsigned char>(file[digits]))) {
    ++digits;
  }
  if (digits == 0 || digits > 6 || digits >= file.size() || file[digits] != '-') return -1;
  if (file.find('\n') != absl::string_view::npos) return -1;  // As the regex's '.' did.
  int n = 0;
  for (size_t i = 0; i < digits; ++i) n = n * 10 + (file[i] - '0');
  return n;
}

absl::StatusOr<std::vector<WorldFile>> FindWorlds(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    return absl::NotFoundError(absl::StrCat("'", dir, "' is not a directory"));
  }
  std::vector<WorldFile> out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const int obstacles = WorldObstacles(e.path().filename().string());
    if (obstacles < 0) continue;
    fs::path scen = e.path();
    scen.replace_extension(".scen");
    if (!fs::exists(scen)) continue;
    out.push_back(WorldFile{obstacles, e.path(), scen});
  }
  if (ec) return absl::PermissionDeniedError(absl::StrCat("cannot list '", dir, "'"));
  if (out.empty()) {
    return absl::NotFoundError(
        absl::StrCat("no rect-NNN-*.json world with a .scen beside it in '", dir, "'"));
  }
  std::sort(out.begin(), out.end(), [](const WorldFile& a, const WorldFile& b) {
    return a.obstacles != b.obstacles ? a.obstacles < b.obstacles : a.json < b.json;
  });
  return out;
}

absl::StatusOr<WorldResult> RunWorld(const WorldFile& wf, const DpOptions& paper_dp, int repeat) {
  WorldResult res;
  res.obstacles = wf.obstacles;
  auto queries = ReadScenarioFile(wf.scen.string());
  if (!queries.ok()) return queries.status();
  auto loaded = LoadPreparedMap(wf.json.string());
  if (!loaded.ok()) return loaded.status();
  res.name = MapName(loaded->map);
  const PreparedMap& pm = *loaded->prepared;
  res.prepare_ms = pm.stats().prepare_ms;
  const absl::Time t0 = absl::Now();
  (void)pm.visibility();
  res.visibility_ms = absl::ToDoubleMilliseconds(absl::Now() - t0);

  res.queries = queries->size();
  for (size_t k = 0; k < queries->size(); ++k) {
    const auto [start, goal] = QueryPoints(MapFormat::kRectWorldJson, (*queries)[k]);
    PlanResult r[kNumMethods];
    bool all_ok = true;
    for (int m = 0; m < kNumMethods; ++m) {
      PlanRequest req;
      req.start = start;
      req.goal = goal;
      req.planner = kMethods[m];
      if (kMethods[m] == PlannerKind::kDp) req.dp = paper_dp;
      r[m] = Plan(pm, req);
      // Planning is deterministic: the repeats only steady the time.
      for (int k = 1; k < repeat; ++k) {
        r[m].total_us = std::min(r[m].total_us, Plan(pm, req).total_us);
      }
      if (!r[m].ok()) {
        all_ok = false;
        res.failures.push_back(absl::StrCat(res.name, " query ", k, " ",
                                            PlannerKindName(kMethods[m]), ": ",
                                            PlanOutcomeName(r[m].outcome), " ", r[m].message));
      }
    }
    if (!all_ok) continue;
    ++res.counted;
    for (int m = 0; m < kNumMethods; ++m) {
      res.mean_length[m] += r[m].length;
      res.mean_ms[m] += r[m].total_us / 1000.0;
    }
    res.mean_optimal += (*queries)[k].optimal;
  }
  if (res.counted > 0) {
    for (int m = 0; m < kNumMethods; ++m) {
      res.mean_length[m] /= res.counted;
      res.mean_ms[m] /= res.counted;
    }
    res.mean_optimal /= res.counted;
  }
  return res;
}

// The paper's improvement ratios (Table 1): positive when P is shorter.
double Ratio(double reference, double p) { return (reference - p) / reference * 100.0; }

// Table 1: the mean path length per world and the paper's improvement
// ratios of dp and dp_plus.
void AppendLengthTable(const std::vector<WorldResult>& results, const DpOptions& dp,
                       std::string* out) {
  absl::StrAppendFormat(
      out,
      "### Table 1: path length\n\n"
      "Mean path length over each world's queries (world units, mm), for the queries every "
      "method answered; dp uses the paper's settings (W = %d, c = %g). Improvement ratios as "
      "in the paper: w.r.t. V-graph (V - P) / V * 100, w.r.t. S-graph (S - P) / S * 100 "
      "(positive = P is shorter).\n\n",
      dp.window, dp.cell_size);
  *out +=
      "| obstacles | queries | exact optimum | V-graph | S-graph | dp (paper) | dp_plus | "
      "dp w.r.t. V [%] | dp w.r.t. S [%] | dp_plus w.r.t. V [%] | dp_plus w.r.t. S [%] |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  double sum[4] = {0, 0, 0, 0};
  int rows = 0;
  for (const WorldResult& r : results) {
    if (r.counted == 0) {
      absl::StrAppendFormat(out, "| %d | 0 of %d | - | - | - | - | - | - | - | - | - |\n",
                            r.obstacles, r.queries);
      continue;
    }
    const double v = r.mean_length[0], s = r.mean_length[1], dp = r.mean_length[2],
                 dpp = r.mean_length[3];
    const double ratios[4] = {Ratio(v, dp), Ratio(s, dp), Ratio(v, dpp), Ratio(s, dpp)};
    for (int k = 0; k < 4; ++k) sum[k] += ratios[k];
    ++rows;
    absl::StrAppendFormat(
        out, "| %d | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f |\n",
        r.obstacles,
        r.counted == r.queries ? absl::StrCat(r.counted)
                               : absl::StrCat(r.counted, " of ", r.queries),
        r.mean_optimal, v, s, dp, dpp, ratios[0], ratios[1], ratios[2], ratios[3]);
  }
  if (rows > 0) {
    absl::StrAppendFormat(out,
                          "| **average** | | | | | | | **%.2f** | **%.2f** | **%.2f** | **%.2f** "
                          "|\n",
                          sum[0] / rows, sum[1] / rows, sum[2] / rows, sum[3] / rows);
  }
  *out +=
      "\nThe paper (Yoon & Park, Table 1) reports on average -1.40 % w.r.t. the V-graph and "
      "13.35 % w.r.t. the S-graph for its DP method.\n\n";
}

// Table 2: preparation and mean query times, then the queries left out.
void AppendTimeTable(const std::vector<WorldResult>& results, int repeat, std::string* out) {
  absl::StrAppendFormat(
      out,
      "### Table 2: computation time\n\n"
      "Mean time per query in ms (one thread, this machine; each query's fastest of %d runs), "
      "over the same queries. "
      "Preparation is per map and shared: the skeleton graph (rasterise, thin, build; used by "
      "S-graph, dp and dp_plus) and the visibility graph (V-graph). The paper's times (0.56 s "
      "to 7.69 s on a Pentium IV) include building the graphs.\n\n"
      "| obstacles | skeleton prep [ms] | V-graph prep [ms] | V-graph [ms] | S-graph [ms] | "
      "dp (paper) [ms] | dp_plus [ms] |\n"
      "|---:|---:|---:|---:|---:|---:|---:|\n",
      repeat);
  for (const WorldResult& r : results) {
    absl::StrAppendFormat(out, "| %d | %.1f | %.1f | %.3f | %.3f | %.3f | %.3f |\n", r.obstacles,
                          r.prepare_ms, r.visibility_ms, r.mean_ms[0], r.mean_ms[1], r.mean_ms[2],
                          r.mean_ms[3]);
  }
  std::vector<std::string> failures;
  for (const WorldResult& r : results) {
    failures.insert(failures.end(), r.failures.begin(), r.failures.end());
  }
  if (!failures.empty()) {
    absl::StrAppendFormat(out, "\nQueries left out (%d failures):\n\n", failures.size());
    for (const std::string& f : failures) absl::StrAppend(out, "- ", f, "\n");
  }
}

}  // namespace

int RunPaperTables(int argc, char** argv) {
  auto flags = ParsedFlags::Parse(argc, argv, 1, Specs());
  if (!flags.ok()) {
    return PrintError(kName, absl::StrCat(flags.status().message(), " (see --help)"), kExitUsage);
  }
  if (flags->help_requested()) {
    PrintUsage(stdout);
    return kExitOk;
  }
  auto dir = flags->GetRequired("worlds");
  if (!dir.ok()) return PrintError(kName, dir.status().message(), kExitUsage);
  auto window = flags->GetInt("window", 3);
  if (!window.ok()) return PrintError(kName, window.status().message(), kExitUsage);
  if (*window < 1 || *window > kMaxWindow || *window % 2 == 0) {
    return PrintError(kName, absl::StrCat("--window must be an odd integer in 1..", kMaxWindow),
                      kExitUsage);
  }
  auto cell = flags->GetDouble("cell", 100);
  if (!cell.ok()) return PrintError(kName, cell.status().message(), kExitUsage);
  if (*cell <= 0) return PrintError(kName, "--cell must be > 0", kExitUsage);
  auto repeat = flags->GetInt("repeat", 5);
  if (!repeat.ok()) return PrintError(kName, repeat.status().message(), kExitUsage);
  if (*repeat < 1 || *repeat > 1000) {
    return PrintError(kName, "--repeat must be in 1..1000", kExitUsage);
  }
  DpOptions paper_dp;
  paper_dp.window = static_cast<int>(*window);
  paper_dp.cell_size = *cell;

  auto worlds = FindWorlds(*dir);
  if (!worlds.ok()) return PrintError(kName, worlds.status(), kExitError);

  std::vector<WorldResult> results;
  for (const WorldFile& wf : *worlds) {
    std::fprintf(stderr, "paper-tables: %s\n", wf.json.filename().string().c_str());
    auto r = RunWorld(wf, paper_dp, static_cast<int>(*repeat));
    if (!r.ok()) return PrintError(kName, r.status(), kExitError);
    results.push_back(std::move(*r));
  }

  std::string out;
  AppendLengthTable(results, paper_dp, &out);
  AppendTimeTable(results, static_cast<int>(*repeat), &out);
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  return kExitOk;
}

}  // namespace dpnav::cli
