// dpnav-tour-oracle: the reference optimum of waypoint tours for the tour
// benchmark, by a method apart from PlanTour's search: every region sampled
// (its centre, `--samples` points on its boundary, and the previous region's
// samples that lie inside it), every leg between two samples the exact
// shortest path (one Dijkstra per source over the map's corner visibility
// graph, each target joined through the corners it sees), and a DP over the
// regions in order. An upper bound of the true optimum within the sampling's
// error (the sum of the regions' arc steps). Slow: for benchmarks only.
//
// usage: dpnav-tour-oracle MAP TOURS.jsonl [SAMPLES]   (stdout: {"id","length"} lines)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <queue>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/planning/prepared_map.h"
#include "nlohmann/json.hpp"

namespace dpnav {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Region {
  Vec2 c;
  double rx = 0, ry = 0;
  bool Contains(const Vec2& p) const {
    if (rx == 0) return p == c;
    const double dx = (p.x() - c.x()) / rx, dy = (p.y() - c.y()) / ry;
    return dx * dx + dy * dy <= 1;
  }
};

class Legs {
 public:
  Legs(const VisibilityGraph& g, const CollisionChecker& checker) : g_(g), checker_(checker) {}

  std::vector<char> Sees(const Vec2& p) const {
    std::vector<char> out(g_.num_nodes());
    for (size_t c = 0; c < out.size(); ++c) out[c] = checker_.SegmentFree(p, g_.nodes()[c]);
    return out;
  }

  std::vector<double> FromSource(const Vec2& s) const {
    const std::vector<char> sees = Sees(s);
    std::vector<double> d(g_.num_nodes(), kInf);
    using Item = std::pair<double, uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    for (uint32_t c = 0; c < d.size(); ++c) {
      if (sees[c]) heap.push({(g_.nodes()[c] - s).norm(), c});
    }
    while (!heap.empty()) {
      const auto [dv, v] = heap.top();
      heap.pop();
      if (dv >= d[v]) continue;
      d[v] = dv;
      for (uint32_t e = g_.edge_start()[v]; e < g_.edge_start()[v + 1]; ++e) {
        const uint32_t w = g_.edge_to()[e];
        if (dv + g_.edge_len()[e] < d[w]) heap.push({dv + g_.edge_len()[e], w});
      }
    }
    return d;
  }

  double Length(const Vec2& s, const std::vector<double>& from_s, const Vec2& t,
                const std::vector<char>& t_sees) const {
    double best = checker_.SegmentFree(s, t) ? (t - s).norm() : kInf;
    for (size_t c = 0; c < from_s.size(); ++c) {
      if (t_sees[c] && from_s[c] < kInf)
        best = std::min(best, from_s[c] + (t - g_.nodes()[c]).norm());
    }
    return best;
  }

 private:
  const VisibilityGraph& g_;
  const CollisionChecker& checker_;
};

double Optimum(const Legs& legs, const CollisionChecker& checker, const Vec2& start,
               const std::vector<Region>& regions, int samples) {
  std::vector<Vec2> layer = {start};
  std::vector<double> cost = {0};
  for (const Region& r : regions) {
    std::vector<Vec2> next = {r.c};
    if (r.rx > 0) {
      for (int k = 0; k < samples; ++k) {
        const double a = 2 * std::numbers::pi * k / samples;
        next.push_back(r.c + Vec2(r.rx * std::cos(a), r.ry * std::sin(a)));
      }
      for (const Vec2& p : layer) {
        if (r.Contains(p)) next.push_back(p);
      }
    }
    std::erase_if(next, [&](const Vec2& p) { return !checker.Inside(p) || !checker.PointFree(p); });
    std::vector<std::vector<char>> sees;
    for (const Vec2& t : next) sees.push_back(legs.Sees(t));
    std::vector<double> next_cost(next.size(), kInf);
    for (size_t i = 0; i < layer.size(); ++i) {
      if (cost[i] == kInf) continue;
      const std::vector<double> from = legs.FromSource(layer[i]);
      for (size_t j = 0; j < next.size(); ++j) {
        next_cost[j] =
            std::min(next_cost[j], cost[i] + legs.Length(layer[i], from, next[j], sees[j]));
      }
    }
    layer = std::move(next);
    cost = std::move(next_cost);
  }
  double best = kInf;
  for (double c : cost) best = std::min(best, c);
  return best;
}

int Run(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: dpnav-tour-oracle MAP TOURS.jsonl [SAMPLES]\n");
    return 2;
  }
  const int samples = argc > 3 ? std::atoi(argv[3]) : 128;
  auto map = ReadMapFile(argv[1]);
  if (!map.ok()) {
    std::fprintf(stderr, "%s\n", std::string(map.status().message()).c_str());
    return 1;
  }
  auto format = MapFormatFromPath(argv[1]);
  const Vec2 offset = format.ok() && *format == MapFormat::kMovingAi ? Vec2(0.5, 0.5) : Vec2(0, 0);
  auto prepared = PreparedMap::Create(*map, {});
  if (!prepared.ok()) return 1;
  auto graph = (*prepared)->visibility();
  if (!graph.ok()) return 1;
  const Legs legs(**graph, (*prepared)->checker());
  std::ifstream in(argv[2]);
  std::string line;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) continue;
    const Vec2 start = Vec2(j["start"][0].get<double>(), j["start"][1].get<double>()) + offset;
    std::vector<Region> regions;
    for (const auto& w : j["via"]) {
      Region r{Vec2(w[0].get<double>(), w[1].get<double>()) + offset};
      if (w.size() >= 3) r.rx = r.ry = w[2].get<double>();
      if (w.size() == 4) r.ry = w[3].get<double>();
      regions.push_back(r);
    }
    regions.push_back({Vec2(j["goal"][0].get<double>(), j["goal"][1].get<double>()) + offset});
    const double len = Optimum(legs, (*prepared)->checker(), start, regions, samples);
    nlohmann::json out;
    out["id"] = j["id"];
    out["length"] = len == kInf ? nlohmann::json() : nlohmann::json(len);
    std::printf("%s\n", out.dump().c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace dpnav

int main(int argc, char** argv) { return dpnav::Run(argc, argv); }
