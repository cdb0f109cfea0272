#include "core/planning/internal/tour_search.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <queue>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "core/planning/internal/tour_geometry.h"
#include "core/planning/internal/visibility_tangent.h"

namespace dpnav::planning_internal {
namespace {

constexpr uint64_t kNoState = std::numeric_limits<uint64_t>::max();
constexpr uint32_t kPollEvery = 256;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The nodes of the layered graph: the corners (ids 0 .. corners - 1), the
// candidates of each region in turn, then the start.
struct Layout {
  const VisibilityGraph* graph = nullptr;
  const std::vector<DeviationRegion>* regions = nullptr;
  std::vector<Vec2> points;
  std::vector<int> region_of;   // Per node: its region (candidates), else -1.
  std::vector<uint32_t> first;  // Per region its first candidate; first[m] = start.
  uint32_t corners = 0;
  uint32_t start = 0;
  uint64_t total = 0;
  std::vector<double> suffix;  // suffix[k]: bound of the tour from region k on.

  int m() const { return static_cast<int>(regions->size()); }
  int LayerOf(uint64_t state) const { return static_cast<int>(state / total); }
  uint32_t NodeOf(uint64_t state) const { return static_cast<uint32_t>(state % total); }
  uint64_t State(int layer, uint32_t node) const { return layer * total + node; }
  double Heuristic(int layer, const Vec2& p) const {
    if (layer >= m()) return 0;
    return DistanceBound(p, (*regions)[layer]) + suffix[layer];
  }
};

Layout MakeLayout(const VisibilityGraph& graph, const Vec2& start,
                  const std::vector<DeviationRegion>& regions) {
  Layout l;
  l.graph = &graph;
  l.regions = &regions;
  l.points = graph.nodes();
  l.corners = static_cast<uint32_t>(l.points.size());
  l.region_of.assign(l.points.size(), -1);
  for (size_t k = 0; k < regions.size(); ++k) {
    l.first.push_back(static_cast<uint32_t>(l.points.size()));
    for (const Vec2& p : RegionCandidates(regions[k])) {
      l.points.push_back(p);
      l.region_of.push_back(static_cast<int>(k));
    }
  }
  l.start = static_cast<uint32_t>(l.points.size());
  l.first.push_back(l.start);
  l.points.push_back(start);
  l.region_of.push_back(-1);
  l.total = l.points.size();
  l.suffix.assign(regions.size(), 0);
  for (size_t k = regions.size() - 1; k-- > 0;) {
    l.suffix[k] = l.suffix[k + 1] + DistanceBound(regions[k], regions[k + 1]);
  }
  return l;
}

// The regions the segment a -> node `to` passes from `layer` on, in order
// along it: appends (region, t) to `passes` when given; returns the layer
// reached at its end. A candidate passes its own region at the end.
int Advance(const Layout& l, const Vec2& a, uint32_t to, int layer,
            std::vector<std::pair<int, double>>* passes = nullptr) {
  const Vec2& b = l.points[to];
  double t = 0;
  while (layer < l.m()) {
    const auto in = SegmentInRegion(a, b, (*l.regions)[layer]);
    const bool ends_in = l.region_of[to] == layer;
    if ((!in.has_value() || in->second < t) && !ends_in) break;
    t = (in.has_value() && in->second >= t) ? std::max(t, in->first) : 1.0;
    if (passes != nullptr) passes->emplace_back(layer, t);
    ++layer;
  }
  return layer;
}

struct Item {
  double f, g;
  uint64_t state, parent;
  bool unchecked;
  bool operator>(const Item& o) const { return f > o.f || (f == o.f && g < o.g); }
};

struct StateInfo {
  double best = kInf;  // Least g pushed by a checked edge.
  uint64_t parent = kNoState;
  bool closed = false;
};

class TourSearch {
 public:
  TourSearch(const Layout& layout, const CollisionChecker& checker, const StopCondition& stop)
      : l_(layout), checker_(checker), stop_(stop) {}

  // Runs A*; returns the goal state, or kNoState (then partial() holds the
  // best state of the deepest layer entered).
  uint64_t Run(PlanOutcome* outcome);
  uint64_t partial() const { return partial_; }
  uint64_t Parent(uint64_t s) const { return info_.at(s).parent; }
  PlanCounters counters;

 private:
  void Push(uint64_t from, double g_from, uint32_t to, bool unchecked);
  void Expand(uint64_t state, double g);
  void NotePartial(const Item& it);

  const Layout& l_;
  const CollisionChecker& checker_;
  const StopCondition& stop_;
  absl::flat_hash_map<uint64_t, StateInfo> info_;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap_;
  uint64_t partial_ = kNoState;
  int partial_layer_ = -1;
  double partial_cost_ = kInf;
};

void TourSearch::Push(uint64_t from, double g_from, uint32_t to, bool unchecked) {
  const Vec2& a = l_.points[l_.NodeOf(from)];
  const int layer = Advance(l_, a, to, l_.LayerOf(from));
  const uint64_t s = l_.State(layer, to);
  const double g = g_from + (l_.points[to] - a).norm();
  StateInfo& info = info_[s];
  if (info.closed) return;
  if (!unchecked) {
    if (g >= info.best) return;
    info.best = g;
  }
  heap_.push({g + l_.Heuristic(layer, l_.points[to]), g, s, from, unchecked});
}

void TourSearch::Expand(uint64_t state, double g) {
  const uint32_t u = l_.NodeOf(state);
  const int layer = l_.LayerOf(state);
  const Vec2& p = l_.points[u];
  const VisibilityGraph& graph = *l_.graph;
  if (u < l_.corners) {
    for (uint32_t e = graph.edge_start()[u]; e < graph.edge_start()[u + 1]; ++e) {
      Push(state, g, graph.edge_to()[e], /*unchecked=*/false);
    }
  } else {
    for (uint32_t q = 0; q < l_.corners; ++q) {
      const Vec2 d = p - l_.points[q];
      const bool on = d.x() == 0 && d.y() == 0;
      if (!on && !Taut(graph.quadrants()[q], d)) continue;
      Push(state, g, q, /*unchecked=*/!on);
    }
  }
  for (uint32_t c = l_.first[layer]; c < l_.first[layer + 1]; ++c) {
    const Vec2 d = l_.points[c] - p;
    const bool on = d.x() == 0 && d.y() == 0;
    if (u < l_.corners && !on && !Taut(graph.quadrants()[u], d)) continue;
    Push(state, g, c, /*unchecked=*/!on);
  }
}

void TourSearch::NotePartial(const Item& it) {
  const int layer = l_.LayerOf(it.state);
  if (it.parent == kNoState || layer < partial_layer_) return;
  const int from_layer = l_.LayerOf(it.parent);
  if (layer == from_layer) return;
  double cost = it.g;
  if (layer > from_layer) {
    std::vector<std::pair<int, double>> passes;
    const Vec2& a = l_.points[l_.NodeOf(it.parent)];
    Advance(l_, a, l_.NodeOf(it.state), from_layer, &passes);
    const double len = (l_.points[l_.NodeOf(it.state)] - a).norm();
    cost = it.g - (1 - passes.back().second) * len;
  }
  if (layer > partial_layer_ || cost < partial_cost_) {
    partial_layer_ = layer;
    partial_cost_ = cost;
    partial_ = it.state;
  }
}

uint64_t TourSearch::Run(PlanOutcome* outcome) {
  const Vec2& s = l_.points[l_.start];
  const int layer0 = Advance(l_, s, l_.start, 0);
  const uint64_t root = l_.State(layer0, l_.start);
  heap_.push({l_.Heuristic(layer0, s), 0, root, kNoState, false});
  partial_ = root;
  partial_layer_ = layer0;
  partial_cost_ = 0;
  uint32_t pops = 0;
  while (!heap_.empty()) {
    if (pops++ % kPollEvery == 0) {
      if (StopReason why = stop_.Check(); why != StopReason::kNone) {
        *outcome = why == StopReason::kCancelled ? PlanOutcome::kCancelled
                                                 : PlanOutcome::kDeadlineExceeded;
        return kNoState;
      }
    }
    const Item it = heap_.top();
    heap_.pop();
    StateInfo& info = info_[it.state];
    if (info.closed) continue;
    if (it.unchecked) {
      ++counters.collision_checks;
      if (!checker_.SegmentFree(l_.points[l_.NodeOf(it.parent)], l_.points[l_.NodeOf(it.state)])) {
        continue;
      }
    }
    info.closed = true;
    info.parent = it.parent;
    ++counters.expanded_nodes;
    NotePartial(it);
    if (l_.LayerOf(it.state) == l_.m()) {
      *outcome = PlanOutcome::kOk;
      return it.state;
    }
    Expand(it.state, it.g);
  }
  *outcome = PlanOutcome::kNoPath;
  return kNoState;
}

// The polyline of the chain of states ending at `last`, cut at the pass
// point of the deepest region; per vertex the region it passes (-1 none).
Polyline Reconstruct(const Layout& l, const TourSearch& search, uint64_t last,
                     std::vector<int>* region_of_vertex) {
  std::vector<uint64_t> chain;
  for (uint64_t s = last; s != kNoState; s = search.Parent(s)) chain.push_back(s);
  std::reverse(chain.begin(), chain.end());
  Polyline path = {l.points[l.NodeOf(chain[0])]};
  region_of_vertex->assign(1, -1);
  double last_t = 1;
  for (size_t i = 1; i < chain.size(); ++i) {
    std::vector<std::pair<int, double>> passes;
    const uint32_t to = l.NodeOf(chain[i]);
    Advance(l, path.back(), to, l.LayerOf(chain[i - 1]), &passes);
    int tag = -1;
    for (const auto& [k, t] : passes) {
      if (k == l.region_of[to]) tag = k;
    }
    last_t = passes.empty() ? 1 : passes.back().second;
    path.push_back(l.points[to]);
    region_of_vertex->push_back(tag);
  }
  if (path.size() >= 2 && last_t < 1) {
    const Vec2 a = path[path.size() - 2];
    path.back() = a + last_t * (path.back() - a);
    region_of_vertex->back() = -1;
  }
  return path;
}

// Cuts the path where it passes the last of `regions` (the greedy in-order
// walk of RegionsPassedInOrder: the path may cross the goal's region before
// it has passed the waypoints).
void CutAtLastPass(const std::vector<DeviationRegion>& regions, Polyline* path) {
  size_t k = 0;
  for (size_t i = 0; i + 1 < path->size(); ++i) {
    const Vec2 a = (*path)[i], b = (*path)[i + 1];
    double t = 0;
    while (k < regions.size()) {
      const auto in = SegmentInRegion(a, b, regions[k]);
      if (!in.has_value() || in->second < t) break;
      t = std::max(t, in->first);
      if (++k == regions.size()) {
        path->resize(i + 2);
        path->back() = a + t * (b - a);
        if (t == 0) path->pop_back();
        return;
      }
    }
  }
}

}  // namespace

std::vector<Vec2> RegionCandidates(const DeviationRegion& region) {
  std::vector<Vec2> out = {region.centre};
  if (region.IsPoint()) return out;
  for (int k = 0; k < kBoundarySamples; ++k) {
    out.push_back(RegionBoundaryPoint(region, 2 * std::numbers::pi * k / kBoundarySamples));
  }
  return out;
}

TourResult SearchTour(const VisibilityGraph& graph, const CollisionChecker& checker,
                      const Vec2& start, const std::vector<DeviationRegion>& regions,
                      const StopCondition& stop) {
  const Layout layout = MakeLayout(graph, start, regions);
  TourSearch search(layout, checker, stop);
  TourResult out;
  const uint64_t goal = search.Run(&out.outcome);
  out.counters = search.counters;
  out.counters.graph_vertices = layout.total;
  if (out.outcome != PlanOutcome::kOk && out.outcome != PlanOutcome::kNoPath) return out;
  const uint64_t last = out.ok() ? goal : search.partial();
  if (last == kNoState) return out;
  std::vector<int> tags;
  out.path = Reconstruct(layout, search, last, &tags);
  const int passed = layout.LayerOf(last);
  const std::vector<DeviationRegion> done(regions.begin(), regions.begin() + passed);
  if (passed > 0) {
    RefineTour(checker, done, &tags, &out.path);
    CutAtLastPass(done, &out.path);
  }
  RegionsPassedInOrder(out.path, done, &out.pass_points);
  out.reached = std::min(passed, static_cast<int>(regions.size()) - 1);
  return out;
}

}  // namespace dpnav::planning_internal
