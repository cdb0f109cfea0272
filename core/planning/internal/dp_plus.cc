// dp_plus's steps:
// 1. Taut: the skeleton path pulled tight in its homotopy class (hull
//    wrapping, dp_taut.h). Exact within the class, and cheap.
// 2. Global: the skeleton often passes the wrong side of an obstacle, or
//    misses a gap narrower than its raster. Every shorter path bends only at
//    convex corners inside the ellipse |s - q| + |q - g| < L (L the taut
//    length). With the map's prepared visibility graph (see
//    PreparedMap::refinement_visibility) an A* over its edges, pruned
//    to that ellipse (dp_vis.h), finds the shortest such path or proves
//    that the taut one is the shortest: the result is exact. Without it, a
//    lazy A* over the ellipse's corners (dp_corridor.h) does the same when
//    there are few enough corners.
// 3. Local (no graph, and the ellipse held too many corners): the same
//    search over the corners near the current path.
// Each candidate is pulled taut again, tested with the map's checker, and
// kept only when it is shorter, so the result is never longer than the
// initial path and always free when it is.
#include "core/planning/internal/dp_plus.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

#include "core/planning/internal/dp_corridor.h"
#include "core/planning/internal/dp_taut.h"
#include "core/planning/internal/dp_vis.h"

namespace dpnav::planning_internal {
namespace {

PlanOutcome FromStop(StopReason reason) {
  return reason == StopReason::kCancelled ? PlanOutcome::kCancelled
                                          : PlanOutcome::kDeadlineExceeded;
}

// Keeps the `keep` corners with the smallest |s - q| + |q - g| (ties by
// index, so the choice is deterministic), in their original order.
void KeepMostPromising(const Vec2& s, const Vec2& g, size_t keep, std::vector<Corner>* corners) {
  if (corners->size() <= keep) return;
  std::vector<std::pair<double, size_t>> cost(corners->size());
  for (size_t i = 0; i < corners->size(); ++i) {
    const Vec2& q = (*corners)[i].p;
    cost[i] = {(q - s).norm() + (q - g).norm(), i};
  }
  std::nth_element(cost.begin(), cost.begin() + static_cast<std::ptrdiff_t>(keep), cost.end());
  cost.resize(keep);
  std::sort(cost.begin(), cost.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  std::vector<Corner> kept;
  kept.reserve(keep);
  for (const auto& c : cost) kept.push_back((*corners)[c.second]);
  corners->swap(kept);
}

void SortUnique(std::vector<Corner>* corners) {
  auto key = [](const Corner& c) { return std::make_tuple(c.p.x(), c.p.y(), c.sx, c.sy); };
  std::sort(corners->begin(), corners->end(),
            [&](const Corner& a, const Corner& b) { return key(a) < key(b); });
  corners->erase(std::unique(corners->begin(), corners->end(),
                             [&](const Corner& a, const Corner& b) { return key(a) == key(b); }),
                 corners->end());
}

class Refiner {
 public:
  Refiner(const CollisionChecker& checker, const DpOptions& options, const DpPlusTuning& tuning,
          PlanCounters* counters, const VisibilityGraph* visibility)
      : checker_(checker),
        options_(options),
        tuning_(tuning),
        counters_(counters),
        visibility_(visibility),
        view_(checker) {}

  ~Refiner() {
    if (counters_ != nullptr) {
      counters_->collision_checks += checks_;
      counters_->dp_iterations += iterations_;
    }
  }

  // Whether Run's result was proven the shortest path (see RefineDpPlus).
  bool exact() const { return exact_; }

  PlanOutcome Run(const Polyline& initial, const StopCondition& stop, Polyline* out) {
    Polyline path = Dedup(initial);
    *out = path;
    if (StopReason why = stop.Check(); why != StopReason::kNone) return FromStop(why);
    if (path.size() <= 2) {
      exact_ = true;  // Straight.
      return PlanOutcome::kOk;
    }
    const Vec2 s = path.front(), g = path.back();

    FocusOn(path);

    // 1. Taut.
    Polyline best = path;
    if (!Tighten(&best)) {
      best = path;
      TautStats st;
      PullTaut(view_, checker_, /*checked=*/true, kMaxPasses, &best, &st);
      checks_ += st.collision_checks;
      iterations_ += static_cast<uint64_t>(st.passes);
    }
    double length = PathLength(best);
    *out = best;
    exact_ = length <= (g - s).norm() * (1 + 1e-12);  // Straight, to rounding.

    // 2. With the map's visibility graph: the exact bounded search over it.
    if (visibility_ != nullptr && length > (g - s).norm() * (1 + 1e-12)) {
      PlanOutcome outcome = PlanOutcome::kOk;
      if (SearchVisibility(s, g, length, stop, &best, &outcome)) {
        *out = Dedup(best);
        exact_ = outcome == PlanOutcome::kOk;
        return outcome;
      }
    }

    // 2. Global: the corners of the length ellipse; when there are too many,
    // the most promising ones plus those near the taut path.
    const double radius = tuning_.local_radius_cells * options_.cell_size;
    bool truncated = true;
    const double straight = (g - s).norm();
    if (tuning_.global_corners > 0 && length > straight * (1 + 1e-12)) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) {
        *out = Dedup(best);
        return FromStop(why);
      }
      corners_.clear();
      view_.CornersInEllipse(s, g, length, &corners_);
      truncated = corners_.size() > static_cast<size_t>(tuning_.global_corners);
      if (truncated) {
        KeepMostPromising(s, g, static_cast<size_t>(tuning_.global_corners), &corners_);
        if (radius > 0) {
          view_.CornersNearPath(best, radius, length, &corners_);
          SortUnique(&corners_);
        }
      }
      Search(truncated ? tuning_.truncated_checks : tuning_.global_checks,
             truncated ? tuning_.truncated_relaxations : tuning_.global_relaxations,
             tuning_.global_weight, INFINITY, stop, &best, &length);
      *out = best;
    }

    // 3. Local, around the new path.
    if (truncated && radius > 0 && stopped_ == StopReason::kNone) {
      for (int round = 0; round < tuning_.local_rounds; ++round) {
        if (stopped_ == StopReason::kNone) stopped_ = stop.Check();
        if (stopped_ != StopReason::kNone) break;
        corners_.clear();
        view_.CornersNearPath(best, radius, length, &corners_);
        if (!Search(tuning_.local_checks, tuning_.local_relaxations, 1.0, INFINITY, stop, &best,
                    &length))
          break;
        *out = best;
      }
    }
    *out = Dedup(best);
    return stopped_ == StopReason::kNone ? PlanOutcome::kOk : FromStop(stopped_);
  }

 private:
  static constexpr int kMaxPasses = 1000;

  // Focuses the view on what everything later lies in: the initial path's
  // bounding box and the ellipse of its length.
  void FocusOn(const Polyline& path) {
    const Vec2 s = path.front(), g = path.back();
    Box region{s, s};
    for (const Vec2& p : path) {
      region.min = region.min.cwiseMin(p);
      region.max = region.max.cwiseMax(p);
    }
    const Box ell = EllipseBounds(s, g, PathLength(path));
    region.min = region.min.cwiseMin(ell.min);
    region.max = region.max.cwiseMax(ell.max);
    view_.Focus(region);
  }

  // The exact bounded search over the map's visibility graph from *best (of
  // `length`). True when it settles the answer (*best is then the optimum,
  // *outcome kOk) or the search stopped (*outcome says why).
  bool SearchVisibility(const Vec2& s, const Vec2& g, double length, const StopCondition& stop,
                        Polyline* best, PlanOutcome* outcome) {
    VisSearchStats vs;
    const bool shorter = BoundedVisibilitySearch(*visibility_, checker_, &view_, s, g, length, stop,
                                                 &candidate_, &vs);
    checks_ += vs.collision_checks;
    iterations_ += 1;
    if (vs.stopped != StopReason::kNone) {
      *outcome = FromStop(vs.stopped);
      return true;
    }
    // The graph's edges were tested when it was built; the path is
    // confirmed with the map's checker all the same (never an invalid path).
    // Without a shorter path the taut one is the optimum. (A graph path
    // that the checker rejects would be a bug; the corner search
    // then still runs.)
    bool settled = !shorter;
    if (shorter) {
      checks_ += candidate_.size() - 1;
      if (checker_.PathFree(candidate_) && PathLength(candidate_) < length) {
        best->swap(candidate_);
        settled = true;
      }
    }
    *outcome = PlanOutcome::kOk;
    return settled;
  }

  // Pulls *path taut without tests, then tests the result once. False (and
  // *path undefined) when the result is not free or not shorter.
  bool Tighten(Polyline* path) {
    const double before = PathLength(*path);
    TautStats st;
    PullTaut(view_, checker_, /*checked=*/false, kMaxPasses, path, &st);
    iterations_ += static_cast<uint64_t>(st.passes);
    checks_ += path->size() > 1 ? path->size() - 1 : 1;
    return checker_.PathFree(*path) && PathLength(*path) <= before;
  }

  // The corner search over corners_, then taut; replaces *best when shorter.
  bool Search(uint64_t max_checks, uint64_t max_relaxations, double weight, double max_edge,
              const StopCondition& stop, Polyline* best, double* length) {
    CorridorStats cs;
    const CorridorLimits limits{*length, max_checks, max_relaxations, weight, max_edge};
    const bool found = CorridorSearch(corners_, checker_, &view_, best->front(), best->back(),
                                      limits, stop, &candidate_, &cs);
    checks_ += cs.collision_checks;
    if (cs.stopped != StopReason::kNone) stopped_ = cs.stopped;
    if (!found) return false;
    raw_ = candidate_;  // Every segment tested free by the search.
    if (!Tighten(&candidate_)) candidate_.swap(raw_);
    const double len = PathLength(candidate_);
    if (!(len < *length)) return false;
    best->swap(candidate_);
    *length = len;
    return true;
  }

  const CollisionChecker& checker_;
  const DpOptions& options_;
  const DpPlusTuning& tuning_;
  PlanCounters* counters_;
  const VisibilityGraph* visibility_;
  ObstacleView view_;
  std::vector<Corner> corners_;
  Polyline candidate_, raw_;
  uint64_t checks_ = 0;
  uint64_t iterations_ = 0;
  StopReason stopped_ = StopReason::kNone;
  bool exact_ = false;
};

}  // namespace

PlanOutcome RefinePlus(const Polyline& initial, const CollisionChecker& checker,
                       const DpOptions& options, const DpPlusTuning& tuning,
                       const StopCondition& stop, Polyline* out, PlanCounters* counters,
                       const VisibilityGraph* visibility, bool* exact) {
  Refiner refiner(checker, options, tuning, counters, visibility);
  const PlanOutcome outcome = refiner.Run(initial, stop, out);
  if (exact != nullptr) *exact = outcome == PlanOutcome::kOk && refiner.exact();
  return outcome;
}

}  // namespace dpnav::planning_internal
