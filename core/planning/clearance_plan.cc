#include "core/planning/clearance_plan.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "core/planning/path_clearance.h"
#include "core/planning/planner.h"

namespace dpnav {
namespace {

absl::Status CheckWanted(double c) {
  if (!std::isfinite(c) || c <= 0) {
    return absl::InvalidArgumentError("min_clearance must be finite and > 0");
  }
  return absl::OkStatus();
}

// The outcomes that end the search: the wanted clearance cannot change them.
bool Final(PlanOutcome o) {
  return o == PlanOutcome::kDeadlineExceeded || o == PlanOutcome::kCancelled ||
         o == PlanOutcome::kInvalidArgument || o == PlanOutcome::kStartOutsideMap ||
         o == PlanOutcome::kGoalOutsideMap;
}

// The path's vertices with extra points so that no two are over `step` apart.
Polyline Densify(const Polyline& path, double step) {
  Polyline out;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  out.push_back(path.back());
  return out;
}

void Append(const Polyline& piece, Polyline* path) {
  for (const Vec2& p : piece) {
    if (path->empty() || path->back() != p) path->push_back(p);
  }
}

struct Stitcher {
  const PreparedMap& base;
  const PreparedMap& grown;
  const PlanRequest& request;
  const StopCondition& stop;
  Polyline path;
  std::vector<ClearancePassage> fallbacks;

  // Adds samples[i..j] as they are, reported as a fallback passage.
  void Fallback(const Polyline& samples, size_t i, size_t j) {
    const Polyline piece(samples.begin() + i, samples.begin() + j + 1);
    ClearancePassage p;
    p.first_vertex = std::max(0, static_cast<int>(path.size()) - 1);
    Append(piece, &path);
    p.last_vertex = static_cast<int>(path.size()) - 1;
    p.from = piece.front();
    p.to = piece.back();
    p.clearance = MinClearance(base.map(), piece).clearance;
    if (!fallbacks.empty() && fallbacks.back().last_vertex == p.first_vertex) {
      fallbacks.back().last_vertex = p.last_vertex;
      fallbacks.back().to = p.to;
      fallbacks.back().clearance = std::min(fallbacks.back().clearance, p.clearance);
      return;
    }
    fallbacks.push_back(p);
  }

  // samples[i..j] all free in the grown map: a path planned in it, else the
  // samples themselves (the run dips out of it between samples).
  absl::Status Wide(const Polyline& samples, size_t i, size_t j) {
    PlanRequest leg = request;
    leg.start = samples[i];
    leg.goal = samples[j];
    leg.goal_tolerance = 0;
    leg.planner =
        request.planner == PlannerKind::kSkeleton ? PlannerKind::kDpPlus : request.planner;
    const PlanResult r = Plan(grown, leg, stop);
    if (r.outcome == PlanOutcome::kDeadlineExceeded || r.outcome == PlanOutcome::kCancelled) {
      return OutcomeToStatus(r.outcome, r.message);
    }
    if (r.ok()) {
      Append(r.path, &path);
    } else {
      Fallback(samples, i, j);
    }
    return absl::OkStatus();
  }
};

}  // namespace

absl::StatusOr<Map> ClearanceMap(const Map& map, double c) {
  if (absl::Status s = CheckWanted(c); !s.ok()) return s;
  auto grown = InflateMap(map, c);
  if (!grown.ok()) return grown.status();
  if (!std::holds_alternative<RectWorld>(*grown)) {
    return absl::InternalError("min_clearance: the grown map is not a rectangle world");
  }
  RectWorld& w = std::get<RectWorld>(*grown);
  const Box b = MapBounds(map);
  const double cx = std::min(c, b.Width()), cy = std::min(c, b.Height());
  w.obstacles.push_back({b.min, Vec2(b.min.x() + cx, b.max.y())});
  w.obstacles.push_back({Vec2(b.max.x() - cx, b.min.y()), b.max});
  w.obstacles.push_back({b.min, Vec2(b.max.x(), b.min.y() + cy)});
  w.obstacles.push_back({Vec2(b.min.x(), b.max.y() - cy), b.max});
  return grown;
}

absl::StatusOr<ClearancePlanResult> PlanWithClearance(const PreparedMap& base,
                                                      const PreparedMap& grown,
                                                      const PlanRequest& request, double c,
                                                      const StopCondition& stop) {
  if (absl::Status s = CheckWanted(c); !s.ok()) return s;
  ClearancePlanResult out;
  out.result = Plan(grown, request, stop);
  if (out.result.ok() || Final(out.result.outcome)) return out;
  return PlanAlongSkeleton(base, grown, request, c, stop);
}

absl::StatusOr<ClearancePlanResult> PlanAlongSkeleton(const PreparedMap& base,
                                                      const PreparedMap& grown,
                                                      const PlanRequest& request, double c,
                                                      const StopCondition& stop) {
  if (absl::Status s = CheckWanted(c); !s.ok()) return s;
  ClearancePlanResult out;
  PlanRequest skeleton = request;
  skeleton.planner = PlannerKind::kSkeleton;
  out.result = Plan(base, skeleton, stop);
  if (!out.result.ok()) return out;
  // Samples c / 4 apart (at most about 2^16 of them).
  const double length = PathLength(out.result.path);
  const Polyline samples = Densify(out.result.path, std::max(c / 4, length / 65536));
  std::vector<char> wide(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) wide[k] = grown.checker().PointFree(samples[k]);
  Stitcher s{base, grown, request, stop, {}, {}};
  s.path.push_back(samples[0]);
  for (size_t i = 0; i + 1 < samples.size();) {
    size_t j = i + 1;
    if (wide[i] && wide[j]) {
      while (j + 1 < samples.size() && wide[j + 1]) ++j;
      if (absl::Status st = s.Wide(samples, i, j); !st.ok()) return st;
    } else {
      while (j + 1 < samples.size() && !wide[j]) ++j;
      s.Fallback(samples, i, j);
    }
    i = j;
  }
  out.result.path = std::move(s.path);
  out.result.length = PathLength(out.result.path);
  out.fallbacks = std::move(s.fallbacks);
  return out;
}

}  // namespace dpnav
