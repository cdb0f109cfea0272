#include "core/planning/internal/clearance_stitch.h"

#include <algorithm>
#include <cmath>

#include "core/planning/path_clearance.h"
#include "core/planning/planner.h"

namespace dpnav::planning_internal {
namespace {

void Append(const Polyline& piece, Polyline* path) {
  for (const Vec2& p : piece) {
    if (path->empty() || path->back() != p) path->push_back(p);
  }
}

}  // namespace

bool FinalOutcome(PlanOutcome o) {
  return o == PlanOutcome::kDeadlineExceeded || o == PlanOutcome::kCancelled ||
         o == PlanOutcome::kInvalidArgument || o == PlanOutcome::kStartOutsideMap ||
         o == PlanOutcome::kGoalOutsideMap;
}

Polyline Densify(const Polyline& path, double step) {
  Polyline out;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  if (!path.empty()) out.push_back(path.back());
  return out;
}

double SampleStep(double length, double c) { return std::max(c / 4, length / 65536); }

// Adds samples[i..j] as they are, reported as a fallback passage.
void Stitcher::Fallback(const Polyline& samples, size_t i, size_t j) {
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
absl::Status Stitcher::Wide(const Polyline& samples, size_t i, size_t j) {
  PlanRequest leg = request;
  leg.start = samples[i];
  leg.goal = samples[j];
  leg.goal_tolerance = 0;
  leg.planner = request.planner == PlannerKind::kSkeleton ? PlannerKind::kDpPlus : request.planner;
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

absl::Status Stitcher::Stitch(const Polyline& piece, double step) {
  const Polyline samples = Densify(piece, step);
  if (samples.empty()) return absl::OkStatus();
  std::vector<char> wide(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) wide[k] = grown.checker().PointFree(samples[k]);
  Append({samples[0]}, &path);
  for (size_t i = 0; i + 1 < samples.size();) {
    size_t j = i + 1;
    if (wide[i] && wide[j]) {
      while (j + 1 < samples.size() && wide[j + 1]) ++j;
      if (absl::Status st = Wide(samples, i, j); !st.ok()) return st;
    } else {
      while (j + 1 < samples.size() && !wide[j]) ++j;
      Fallback(samples, i, j);
    }
    i = j;
  }
  return absl::OkStatus();
}

}  // namespace dpnav::planning_internal
