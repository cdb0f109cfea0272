#include "core/planning/clearance_tour.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "absl/time/clock.h"
#include "core/planning/clearance_dial.h"
#include "core/planning/internal/clearance_stitch.h"

namespace dpnav {
namespace {

using planning_internal::FinalOutcome;

// The tour on the map itself, each leg along the skeleton; the tour's own
// planner when the skeleton's legs reach fewer regions.
TourResult BaseTour(const PreparedMap& base, const TourRequest& tour, const StopCondition& stop) {
  TourRequest skeleton = tour;
  skeleton.planner = PlannerKind::kSkeleton;
  TourResult r = PlanTour(base, skeleton, stop);
  if (r.ok() || FinalOutcome(r.outcome) || tour.planner == PlannerKind::kSkeleton) return r;
  TourResult own = PlanTour(base, tour, stop);
  const bool better = own.ok() || FinalOutcome(own.outcome) || own.reached > r.reached ||
                      (r.path.empty() && !own.path.empty());
  return better ? own : r;
}

void PushDistinct(const Vec2& p, Polyline* path) {
  if (path->empty() || path->back() != p) path->push_back(p);
}

struct OnPath {
  size_t segment = 0;
  double t = 0;
};

// Where `q` lies on `path`, at or after (segment, t): the first segment
// within a rounding error of it.
std::optional<OnPath> Locate(const Polyline& path, const Vec2& q, const OnPath& from) {
  for (size_t s = from.segment; s + 1 < path.size(); ++s) {
    const Vec2 a = path[s], d = path[s + 1] - a;
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((q - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    const double scale = 1 + std::max(a.cwiseAbs().maxCoeff(), q.cwiseAbs().maxCoeff());
    if ((a + t * d - q).norm() > 1e-7 * scale) continue;
    if (s == from.segment && t < from.t - 1e-9) continue;
    return OnPath{s, t};
  }
  return std::nullopt;
}

// `path` cut at each of `points` (in order along it): consecutive pieces,
// each point the last vertex of one piece and the first of the next.
std::vector<Polyline> SplitAt(const Polyline& path, const std::vector<Vec2>& points) {
  std::vector<Polyline> pieces(1, Polyline{path.front()});
  OnPath at;
  for (const Vec2& q : points) {
    const std::optional<OnPath> found = Locate(path, q, at);
    if (!found.has_value()) continue;  // Checked after stitching.
    for (size_t v = at.segment + 1; v <= found->segment; ++v) PushDistinct(path[v], &pieces.back());
    PushDistinct(q, &pieces.back());
    pieces.push_back({q});
    at = *found;
  }
  for (size_t v = at.segment + 1; v < path.size(); ++v) PushDistinct(path[v], &pieces.back());
  return pieces;
}

// The regions `r` passed: its first pass_points.size() of the waypoints
// then the goal.
std::vector<DeviationRegion> PassedRegions(const TourRequest& tour, const TourResult& r) {
  std::vector<DeviationRegion> regions;
  for (size_t k = 0; k < r.pass_points.size(); ++k) {
    regions.push_back(k < tour.waypoints.size() ? tour.waypoints[k] : tour.goal);
  }
  return regions;
}

}  // namespace

absl::StatusOr<ClearanceTourResult> PlanTourWithClearance(const PreparedMap& base,
                                                          const PreparedMap& grown,
                                                          const TourRequest& tour, double c,
                                                          const StopCondition& stop) {
  if (!std::isfinite(c) || c <= 0) {
    return absl::InvalidArgumentError("min_clearance must be finite and > 0");
  }
  const absl::Time t0 = absl::Now();
  ClearanceTourResult out;
  out.tour = PlanTour(grown, tour, stop);
  if (out.tour.ok() || FinalOutcome(out.tour.outcome)) return out;
  out.tour = BaseTour(base, tour, stop);
  const bool partial = out.tour.outcome == PlanOutcome::kNoPath && !out.tour.path.empty();
  if (out.tour.ok() || partial) {
    PlanRequest legs;
    legs.planner = tour.planner;
    planning_internal::Stitcher s{base, grown, legs, stop, {}, {}};
    const double step = planning_internal::SampleStep(PathLength(out.tour.path), c);
    for (const Polyline& piece : SplitAt(out.tour.path, out.tour.pass_points)) {
      if (absl::Status st = s.Stitch(piece, step); !st.ok()) return st;
    }
    const std::vector<DeviationRegion> passed = PassedRegions(tour, out.tour);
    if (RegionsPassedInOrder(s.path, passed) == static_cast<int>(passed.size())) {
      out.tour.path = std::move(s.path);
      out.fallbacks = std::move(s.fallbacks);
    } else {
      // A pass point could not be kept (it always can: they are vertices of
      // the tour): the whole path is one fallback passage.
      out.fallbacks = {WholePathPassage(base.map(), out.tour.path)};
    }
    out.tour.length = PathLength(out.tour.path);
  }
  out.tour.total_us = absl::ToDoubleMicroseconds(absl::Now() - t0);
  return out;
}

}  // namespace dpnav
