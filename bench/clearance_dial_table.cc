// dpnav-clearance-dial: the clearance/length dial of bench/README.md. For
// each map and the first N queries of its scenario, PlanWithClearanceWeight
// at each weight (0 = dp_plus, 1 = the skeleton path). Prints one markdown
// row per map and weight, medians over the queries: the clearance asked for
// (w times the skeleton route's greatest), the least clearance outside the
// reported passages and over the whole path (exact, MinClearance), the
// length over dp_plus's, the share of the length in fallback passages, and
// the time per query including the grown map's preparation (per request, as
// the server does it).
//
//   dpnav-clearance-dial W1,W2,... N MAP.yaml[:SCEN] ...
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "bench/map_and_scenario.h"
#include "core/planning/clearance_dial.h"
#include "core/planning/path_clearance.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The least clearance of the path's segments outside every passage
// (infinity when all of it is in passages).
double KeptOutside(const dpnav::Map& map, const dpnav::ClearancePlanResult& r) {
  double kept = std::numeric_limits<double>::infinity();
  const dpnav::Polyline& path = r.result.path;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    bool inside = false;
    for (const dpnav::ClearancePassage& f : r.fallbacks) {
      inside =
          inside || (static_cast<int>(i) >= f.first_vertex && static_cast<int>(i) < f.last_vertex);
    }
    if (!inside) kept = std::min(kept, dpnav::MinClearance(map, {path[i], path[i + 1]}).clearance);
  }
  return kept;
}

struct Row {
  std::vector<double> target, kept, least, ratio, share, ms;
};

int RunMap(const std::vector<double>& weights, size_t limit, const std::string& arg) {
  auto input = dpnav::bench::ReadMapAndScenario(arg);
  if (!input) return 1;
  const dpnav::Map* map = &input->map;
  const std::vector<dpnav::ScenarioQuery>* scen = &input->queries;
  auto base = dpnav::PreparedMap::Create(*map, {});
  if (!base.ok()) {
    std::fprintf(stderr, "%s: cannot prepare the map\n", arg.c_str());
    return 1;
  }
  std::vector<Row> rows(weights.size());
  for (size_t n = 0; n < scen->size() && n < limit; ++n) {
    dpnav::PlanRequest req;
    req.start = (*scen)[n].start;
    req.goal = (*scen)[n].goal;
    const dpnav::PlanResult dp = dpnav::Plan(**base, req);
    if (!dp.ok() || dp.length <= 0) continue;
    for (size_t k = 0; k < weights.size(); ++k) {
      const auto t = std::chrono::steady_clock::now();
      auto r = dpnav::PlanWithClearanceWeight(**base, req, weights[k]);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
      if (!r.ok() || !r->plan.result.ok()) continue;
      const dpnav::Polyline& path = r->plan.result.path;
      double narrow = 0;
      for (const dpnav::ClearancePassage& f : r->plan.fallbacks) {
        for (int v = f.first_vertex; v < f.last_vertex; ++v)
          narrow += (path[v + 1] - path[v]).norm();
      }
      Row& row = rows[k];
      row.target.push_back(r->clearance_target);
      const double kept = KeptOutside((*base)->map(), r->plan);
      if (kept < std::numeric_limits<double>::infinity()) row.kept.push_back(kept);
      row.least.push_back(dpnav::MinClearance((*base)->map(), path).clearance);
      row.ratio.push_back(dpnav::PathLength(path) / dp.length);
      row.share.push_back(narrow / std::max(1e-12, dpnav::PathLength(path)));
      row.ms.push_back(ms);
    }
  }
  for (size_t k = 0; k < weights.size(); ++k) {
    const Row& row = rows[k];
    // "-": every query's path is all passages (w = 1: the skeleton path).
    char kept[32] = "-";
    if (!row.kept.empty()) std::snprintf(kept, sizeof kept, "%.3f", Median(row.kept));
    std::printf("| %s | %.3g | %zu | %.3f | %s (%zu) | %.3f | %.3f | %.3f | %.1f |\n", arg.c_str(),
                weights[k], row.ratio.size(), Median(row.target), kept, row.kept.size(),
                Median(row.least), Median(row.ratio), Median(row.share), Median(row.ms));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> weights;
  size_t limit = 0;
  bool ok = argc >= 4 && absl::SimpleAtoi(argv[2], &limit);
  for (absl::string_view w : absl::StrSplit(argc >= 2 ? argv[1] : "", ',')) {
    double v = 0;
    ok = ok && absl::SimpleAtod(w, &v) && dpnav::CheckClearanceWeight(v).ok();
    weights.push_back(v);
  }
  if (!ok) {
    std::fprintf(stderr, "usage: dpnav-clearance-dial W1,W2,... N MAP.yaml[:SCEN] ...\n");
    return 2;
  }
  std::printf(
      "| map | w | queries | clearance asked | kept outside passages (queries) | least clearance | "
      "length "
      "/ dp_plus | length in passages | ms per query |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  int rc = 0;
  for (int k = 3; k < argc; ++k) rc |= RunMap(weights, limit, argv[k]);
  return rc;
}
