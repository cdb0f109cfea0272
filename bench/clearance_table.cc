// dpnav-clearance-table: the clearance/length table of bench/README.md. For
// each map and its scenario, every query planned three ways on the map as
// given: dp_plus (the shortest), the skeleton path (the widest), and
// PlanWithClearance with the wanted clearance C. Prints one markdown row per
// map: median minimum clearance (exact, MinClearance) and median length over
// dp_plus's (clearance also of the path without its first and last C of
// length: "inner", since queries often start by a wall), the median share of the clearance path's
// length in fallback passages, the queries with one, and the median plan time of the clearance path
// (its grown map's preparation timed once, separately).
//
//   dpnav-clearance-table C MAP.yaml[:SCEN] ...   (SCEN default: MAP with .scen)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/map_and_scenario.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/path_clearance.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace {

using dpnav::PlannerKind;

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

// The path without its first and last `trim` of length (the ends sit where
// the queries put them, often by a wall); empty when it is shorter than
// 2 trim.
dpnav::Polyline Trimmed(const dpnav::Polyline& path, double trim) {
  const double total = dpnav::PathLength(path);
  dpnav::Polyline out;
  if (total <= 2 * trim) return out;
  double at = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    const double lo = std::max(trim, at), hi = std::min(total - trim, at + len);
    if (len > 0 && lo <= hi) {
      const dpnav::Vec2 a = path[i] + (path[i + 1] - path[i]) * ((lo - at) / len);
      const dpnav::Vec2 b = path[i] + (path[i + 1] - path[i]) * ((hi - at) / len);
      if (out.empty() || out.back() != a) out.push_back(a);
      out.push_back(b);
    }
    at += len;
  }
  return out;
}

struct Columns {
  std::vector<double> clear[3], inner[3], ratio[3], time_ms, dp_ms, narrow_share;
  int fallback = 0, queries = 0;
};

int RunMap(double c, const std::string& arg) {
  auto input = dpnav::bench::ReadMapAndScenario(arg);
  if (!input) return 1;
  const dpnav::Map* map = &input->map;
  const std::vector<dpnav::ScenarioQuery>* scen = &input->queries;
  auto base = dpnav::PreparedMap::Create(*map, {});
  const auto t0 = std::chrono::steady_clock::now();
  auto cmap = dpnav::ClearanceMap(base.ok() ? (*base)->map() : *map, c);
  auto grown = cmap.ok() ? dpnav::PreparedMap::Create(*cmap, {})
                         : absl::StatusOr<std::shared_ptr<const dpnav::PreparedMap>>(cmap.status());
  const double grow_ms = Ms(t0);
  if (!base.ok() || !grown.ok()) {
    std::fprintf(stderr, "%s: cannot prepare the map\n", arg.c_str());
    return 1;
  }
  Columns col;
  for (const dpnav::ScenarioQuery& q : *scen) {
    dpnav::PlanRequest req;
    req.start = q.start;
    req.goal = q.goal;
    const dpnav::PlanResult dp = dpnav::Plan(**base, req);
    req.planner = PlannerKind::kSkeleton;
    const dpnav::PlanResult sk = dpnav::Plan(**base, req);
    req.planner = PlannerKind::kDpPlus;
    const auto t = std::chrono::steady_clock::now();
    auto mc = dpnav::PlanWithClearance(**base, **grown, req, c);
    const double ms = Ms(t);
    if (!dp.ok() || !sk.ok() || !mc.ok() || !mc->result.ok() || dp.length <= 0) continue;
    const dpnav::Polyline* paths[3] = {&dp.path, &sk.path, &mc->result.path};
    for (int k = 0; k < 3; ++k) {
      col.clear[k].push_back(dpnav::MinClearance((*base)->map(), *paths[k]).clearance);
      const dpnav::Polyline mid = Trimmed(*paths[k], c);
      if (!mid.empty()) col.inner[k].push_back(dpnav::MinClearance((*base)->map(), mid).clearance);
      col.ratio[k].push_back(dpnav::PathLength(*paths[k]) / dp.length);
    }
    col.time_ms.push_back(ms);
    col.dp_ms.push_back(dp.total_us * 1e-3);
    double narrow = 0;
    const dpnav::Polyline& path = mc->result.path;
    for (const dpnav::ClearancePassage& f : mc->fallbacks) {
      for (int v = f.first_vertex; v < f.last_vertex; ++v) narrow += (path[v + 1] - path[v]).norm();
    }
    col.narrow_share.push_back(narrow / std::max(1e-12, mc->result.length));
    col.fallback += mc->fallbacks.empty() ? 0 : 1;
    ++col.queries;
  }
  std::printf(
      "| %s | %d | %.3g | %.3f (%.3f) | %.3f (%.3f) | %.3f | %.3f (%.3f) | %.3f | %.3f | %d | "
      "%.1f | %.1f | %.0f |\n",
      arg.c_str(), col.queries, c, Median(col.clear[0]), Median(col.inner[0]), Median(col.clear[1]),
      Median(col.inner[1]), Median(col.ratio[1]), Median(col.clear[2]), Median(col.inner[2]),
      Median(col.ratio[2]), Median(col.narrow_share), col.fallback, Median(col.dp_ms),
      Median(col.time_ms), grow_ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: dpnav-clearance-table C MAP.yaml[:SCEN] ...\n");
    return 2;
  }
  const double c = std::atof(argv[1]);
  std::printf(
      "| map | queries | C | dp_plus clearance (inner) | skeleton clearance (inner) | skeleton "
      "length | min_clearance clearance (inner) | min_clearance length | length in fallbacks | "
      "queries with fallback | dp_plus ms | min_clearance ms | grown map ms |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int rc = 0;
  for (int k = 2; k < argc; ++k) rc |= RunMap(c, argv[k]);
  return rc;
}
