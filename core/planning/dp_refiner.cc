// RefineDp: the paper's eq. (5) over W x W candidate grids, as written.
// RefineDpPlus: internal/dp_plus.cc (taut pull, then a corner search that
// may move the path to the other side of obstacles).
#include "core/planning/dp_refiner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "core/planning/internal/dp_plus.h"
#include "core/planning/internal/dp_taut.h"

namespace dpnav {
namespace {

using planning_internal::Dedup;

PlanOutcome FromStop(StopReason reason) {
  return reason == StopReason::kCancelled ? PlanOutcome::kCancelled
                                          : PlanOutcome::kDeadlineExceeded;
}

// Counts collision tests so the callers' counters stay honest.
class CountingChecker {
 public:
  CountingChecker(const CollisionChecker& checker, PlanCounters* counters)
      : checker_(checker), counters_(counters) {}
  bool PointFree(const Vec2& p) {
    ++checks_;
    return checker_.PointFree(p);
  }
  bool SegmentFree(const Vec2& a, const Vec2& b) {
    ++checks_;
    return checker_.SegmentFree(a, b);
  }
  void Add(uint64_t n) { checks_ += n; }
  const CollisionChecker& checker() const { return checker_; }
  ~CountingChecker() {
    if (counters_ != nullptr) counters_->collision_checks += checks_;
  }

 private:
  const CollisionChecker& checker_;
  PlanCounters* counters_;
  uint64_t checks_ = 0;
};

// One DP sweep of eq. (5): stages 0 and M-1 are the fixed endpoints, stage k
// in between offers cands[cand_start[k] .. cand_start[k+1]). The current via
// point must be each stage's first candidate, so ties keep the current path.
// A transition is allowed when its segment is free; predecessors are tried
// cheapest first, so each candidate stops at its first free one (the same
// minimum as testing them all). Returns the best length (inf when the goal is
// unreachable) and writes the chosen path.
class DpSweep {
 public:
  // `stop` is polled every kPollStages stages; when it fires the sweep is
  // abandoned (inf, *why set) and the caller keeps its current path.
  double Run(const std::vector<Vec2>& cands, const std::vector<int>& cand_start,
             const StopCondition& stop, CountingChecker* checker, Polyline* best, StopReason* why) {
    const int stages = static_cast<int>(cand_start.size()) - 1;
    const size_t total = cands.size();
    dist_.assign(total, kInf);
    back_.assign(total, -1);
    dist_[0] = 0;  // Stage 0: the start.
    for (int k = 1; k < stages; ++k) {
      if (k % kPollStages == 0) {
        if ((*why = stop.Check()) != StopReason::kNone) return kInf;
      }
      const int p0 = cand_start[k - 1], p1 = cand_start[k];
      const int c0 = cand_start[k], c1 = cand_start[k + 1];
      const bool last = k == stages - 1;
      for (int a = c0; a < c1; ++a) {
        // Inner candidates must be free points (the endpoints are given).
        if (!last && a != c0 && !checker->PointFree(cands[a])) continue;
        order_.clear();
        for (int b = p0; b < p1; ++b) {
          if (dist_[b] == kInf) continue;
          order_.push_back({dist_[b] + (cands[a] - cands[b]).norm(), b});
        }
        std::sort(order_.begin(), order_.end());
        for (const auto& [d, b] : order_) {
          if (checker->SegmentFree(cands[b], cands[a])) {
            dist_[a] = d;
            back_[a] = b;
            break;
          }
        }
      }
    }
    const int goal = cand_start[stages - 1];
    if (dist_[goal] == kInf) return kInf;
    best->assign(stages, Vec2::Zero());
    int at = goal;
    for (int k = stages - 1; k >= 0; --k) {
      (*best)[k] = cands[at];
      at = back_[at];
    }
    return dist_[goal];
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  static constexpr int kPollStages = 32;
  std::vector<double> dist_;
  std::vector<int> back_;
  std::vector<std::pair<double, int>> order_;
};

// The W x W offsets of cell size c, the centre first.
std::vector<Vec2> WindowOffsets(int window, double c) {
  std::vector<Vec2> off;
  const int half = window / 2;
  off.push_back(Vec2(0, 0));
  for (int dy = -half; dy <= half; ++dy) {
    for (int dx = -half; dx <= half; ++dx) {
      if (dx != 0 || dy != 0) off.push_back(Vec2(dx * c, dy * c));
    }
  }
  return off;
}

// Paper-style iterations with a fixed cell size. Returns kOk or the stop
// outcome; *path is always a free path no longer than on entry.
PlanOutcome IterateGridDp(const std::vector<Vec2>& offsets, int max_iterations, double tolerance,
                          const StopCondition& stop, CountingChecker* checker, Polyline* path,
                          PlanCounters* counters) {
  DpSweep sweep;
  std::vector<Vec2> cands;
  std::vector<int> start;
  Polyline next;
  double length = PathLength(*path);
  for (int it = 0; it < max_iterations; ++it) {
    if (path->size() <= 2) break;
    if (StopReason why = stop.Check(); why != StopReason::kNone) return FromStop(why);
    cands.clear();
    start.clear();
    const size_t m = path->size();
    for (size_t k = 0; k < m; ++k) {
      start.push_back(static_cast<int>(cands.size()));
      if (k == 0 || k + 1 == m) {
        cands.push_back((*path)[k]);
        continue;
      }
      for (const Vec2& o : offsets) cands.push_back((*path)[k] + o);
    }
    start.push_back(static_cast<int>(cands.size()));
    StopReason why = StopReason::kNone;
    const double len = sweep.Run(cands, start, stop, checker, &next, &why);
    if (why != StopReason::kNone) return FromStop(why);
    if (counters != nullptr) ++counters->dp_iterations;
    if (!(len < length)) break;  // No gain (or unreachable: keep the path).
    const double gain = length - len;
    path->swap(next);
    length = len;
    if (gain < tolerance) break;
  }
  return PlanOutcome::kOk;
}

}  // namespace

PlanOutcome RefineDp(const Polyline& initial, const CollisionChecker& checker,
                     const DpOptions& options, const StopCondition& stop, Polyline* out,
                     PlanCounters* counters) {
  Polyline path = Dedup(initial);
  CountingChecker counting(checker, counters);
  PlanOutcome outcome = PlanOutcome::kOk;
  if (StopReason why = stop.Check(); why != StopReason::kNone) {
    outcome = FromStop(why);
  } else {
    const int window = std::max(1, options.window | 1);
    outcome =
        IterateGridDp(WindowOffsets(window, options.cell_size), std::max(1, options.max_iterations),
                      options.tolerance, stop, &counting, &path, counters);
  }
  *out = Dedup(path);
  return outcome;
}

PlanOutcome RefineDpPlus(const Polyline& initial, const CollisionChecker& checker,
                         const DpOptions& options, const StopCondition& stop, Polyline* out,
                         PlanCounters* counters, const VisibilityGraph* visibility, bool* exact) {
  if (exact != nullptr) *exact = false;
  if (planning_internal::ObstacleView(checker).supported()) {
    return planning_internal::RefinePlus(initial, checker, options,
                                         planning_internal::DpPlusTuning(), stop, out, counters,
                                         visibility, exact);
  }
  // A map kind without corner access: the paper's DP, coarse to fine.
  Polyline path = Dedup(initial);
  CountingChecker counting(checker, counters);
  PlanOutcome o = PlanOutcome::kOk;
  if (StopReason why = stop.Check(); why != StopReason::kNone) o = FromStop(why);
  const int window = std::max(3, options.window | 1);
  for (double c = options.cell_size * 8; c >= options.cell_size * 0.99 && o == PlanOutcome::kOk;
       c /= 2) {
    o = IterateGridDp(WindowOffsets(window, c), std::max(1, options.max_iterations),
                      options.tolerance, stop, &counting, &path, counters);
  }
  *out = Dedup(path);
  return o;
}

}  // namespace dpnav
