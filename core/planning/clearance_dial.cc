#include "core/planning/clearance_dial.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "core/planning/path_clearance.h"
#include "core/planning/planner.h"

namespace dpnav {
namespace {

// On a grid, rings of cells around p's cell, nearest first: a cell k rings
// out is at least (k - 1) cells from p, so the search stops once that passes
// the best found (MinClearance's widening squares cost far more in open
// halls, where the dial's route runs).
double GridPointClearance(const OccupancyGrid& g, const Vec2& p) {
  const Box bounds = MapBounds(Map(g));
  double best = std::max(0.0, std::min({p.x() - bounds.min.x(), bounds.max.x() - p.x(),
                                        p.y() - bounds.min.y(), bounds.max.y() - p.y()}));
  const double r = g.resolution;
  auto cell = [&](double v, double o, int n) {
    return static_cast<int>(std::clamp(std::floor((v - o) / r), 0.0, static_cast<double>(n - 1)));
  };
  const int ci = cell(p.x(), g.origin.x(), g.width), cj = cell(p.y(), g.origin.y(), g.height);
  auto offer = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= g.width || j >= g.height || !g.Blocked(i, j)) return;
    const Box b = g.CellBox(i, j);
    best = std::min(best, (p - p.cwiseMax(b.min).cwiseMin(b.max)).norm());
  };
  const int rings = std::max(g.width, g.height);
  for (int k = 0; k <= rings && (k - 1) * r <= best; ++k) {
    if (k == 0) {
      offer(ci, cj);
      continue;
    }
    for (int d = -k; d <= k; ++d) {
      offer(ci + d, cj - k);
      offer(ci + d, cj + k);
      if (d != -k && d != k) {
        offer(ci - k, cj + d);
        offer(ci + k, cj + d);
      }
    }
  }
  return best;
}

double PointClearance(const Map& map, const Vec2& p) {
  if (const auto* g = std::get_if<OccupancyGrid>(&map)) return GridPointClearance(*g, p);
  return MinClearance(map, {p}).clearance;
}

}  // namespace

absl::Status CheckClearanceWeight(double w) {
  if (!std::isfinite(w) || w < 0 || w > 1) {
    return absl::InvalidArgumentError("clearance_weight must be finite and in [0, 1]");
  }
  return absl::OkStatus();
}

double RouteClearance(const Map& map, const Polyline& path) {
  if (path.empty()) return 0;
  const double step = PathLength(path) / kRouteClearanceSamples;
  double best = 0;
  // Clearance is 1-Lipschitz: a sample within `best - known` of the last
  // point measured cannot beat `best`, so most samples are skipped unmeasured.
  Vec2 known_at = path[0];
  double known = PointClearance(map, path[0]);
  best = known;
  auto offer = [&](const Vec2& p) {
    if (known + (p - known_at).norm() <= best) return;
    known = PointClearance(map, p);
    known_at = p;
    best = std::max(best, known);
  };
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    const int n = step > 0 ? std::max(1, static_cast<int>(std::ceil((b - a).norm() / step))) : 1;
    for (int k = 1; k <= n; ++k) offer(a + (b - a) * (static_cast<double>(k) / n));
  }
  return best;
}

ClearancePassage WholePathPassage(const Map& map, const Polyline& path) {
  ClearancePassage p;
  if (path.empty()) return p;
  p.last_vertex = static_cast<int>(path.size()) - 1;
  p.from = path.front();
  p.to = path.back();
  p.clearance = MinClearance(map, path).clearance;
  return p;
}

absl::StatusOr<ClearanceWeightResult> PlanWithClearanceWeight(const PreparedMap& base,
                                                              const PlanRequest& request,
                                                              double weight,
                                                              const StopCondition& stop) {
  if (absl::Status s = CheckClearanceWeight(weight); !s.ok()) return s;
  ClearanceWeightResult out;
  if (weight == 0) {
    out.plan.result = Plan(base, request, stop);
    return out;
  }
  PlanRequest skeleton = request;
  skeleton.planner = PlannerKind::kSkeleton;
  PlanResult widest = Plan(base, skeleton, stop);
  if (!widest.ok()) {
    out.plan.result = std::move(widest);
    return out;
  }
  const double c = weight * RouteClearance(base.map(), widest.path);
  out.clearance_target = c;
  if (weight == 1 || c <= 0) {
    // c <= 0: the route touches the blocked set everywhere; nothing to keep.
    if (c > 0) out.plan.fallbacks.push_back(WholePathPassage(base.map(), widest.path));
    if (c <= 0 && weight < 1) widest = Plan(base, request, stop);
    out.plan.result = std::move(widest);
    return out;
  }
  auto grown_map = ClearanceMap(base.map(), c);
  if (!grown_map.ok()) return grown_map.status();
  auto grown = PreparedMap::Create(*grown_map, {}, stop);
  if (!grown.ok()) return grown.status();
  auto planned = PlanAlongSkeleton(base, **grown, request, c, stop);
  if (!planned.ok()) return planned.status();
  out.plan = *std::move(planned);
  return out;
}

}  // namespace dpnav
