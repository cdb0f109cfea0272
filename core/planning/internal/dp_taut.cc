#include "core/planning/internal/dp_taut.h"

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace dpnav::planning_internal {

bool HullChain(const Vec2& a, const Vec2& c, double side, std::vector<Vec2>* points,
               std::vector<Vec2>* chain) {
  std::vector<Vec2>& pts = *points;
  pts.push_back(a);
  pts.push_back(c);
  auto less = [](const Vec2& p, const Vec2& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  };
  std::sort(pts.begin(), pts.end(), less);
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() == 2) return true;  // Only a and c: the chord.
  // Andrew's monotone chain, counter-clockwise, collinear points dropped.
  const size_t n = pts.size();
  std::vector<Vec2> hull(2 * n);
  size_t h = 0;
  for (size_t i = 0; i < n; ++i) {
    while (h >= 2 && Cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  for (size_t i = n - 1, lower = h + 1; i-- > 0;) {
    while (h >= lower && Cross(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  --h;  // The first point is repeated at the end.
  size_t ia = h, ic = h;
  for (size_t k = 0; k < h; ++k) {
    if (hull[k] == a) ia = k;
    if (hull[k] == c) ic = k;
  }
  if (ia == h || ic == h) return false;
  if (side < 0) {
    // b right of a->c: the counter-clockwise walk from a reaches c on b's side.
    for (size_t k = (ia + 1) % h; k != ic; k = (k + 1) % h) chain->push_back(hull[k]);
  } else {
    const size_t start = chain->size();
    for (size_t k = (ic + 1) % h; k != ia; k = (k + 1) % h) chain->push_back(hull[k]);
    std::reverse(chain->begin() + static_cast<std::ptrdiff_t>(start), chain->end());
  }
  return true;
}

Polyline Dedup(const Polyline& path) {
  Polyline out;
  out.reserve(path.size());
  for (const Vec2& p : path) {
    if (out.empty() || out.back() != p) out.push_back(p);
  }
  return out;
}

namespace {

// Whether every segment of a, chain..., c is free by the checker.
bool ChainFree(const CollisionChecker& checker, const Vec2& a, const std::vector<Vec2>& chain,
               const Vec2& c, TautStats* stats) {
  Vec2 prev = a;
  for (size_t m = 0; m <= chain.size(); ++m) {
    const Vec2& q = m < chain.size() ? chain[m] : c;
    ++stats->collision_checks;
    if (!checker.SegmentFree(prev, q)) return false;
    prev = q;
  }
  return true;
}

// What one pass does with the via point b between a (already placed) and c.
enum class ViaStep {
  kKeep,     // b stays.
  kDrop,     // The chord a-c replaces a-b-c.
  kReplace,  // The hull chain in *chain replaces b.
};

// The step for b: dropped when the triangle (a, b, c) holds no obstacle,
// replaced by the hull chain of the corners inside it otherwise, kept when
// that chain is b itself or degenerate (or, with `checked`, not confirmed
// free). `pts` is scratch space.
ViaStep TightenVia(const ObstacleView& view, const CollisionChecker& checker, bool checked,
                   const Vec2& a, const Vec2& b, const Vec2& c, std::vector<Vec2>* pts,
                   std::vector<Vec2>* chain, TautStats* stats) {
  pts->clear();
  const double area = Cross(a, c, b);
  const int hits = area == 0 ? 0 : view.TriangleCorners(a, b, c, pts);
  if (hits == 0) {
    if (checked) {
      ++stats->collision_checks;
      if (!checker.SegmentFree(a, c)) return ViaStep::kKeep;
    }
    return ViaStep::kDrop;
  }
  chain->clear();
  if (pts->empty() || !HullChain(a, c, area > 0 ? 1.0 : -1.0, pts, chain) || chain->empty() ||
      (chain->size() == 1 && (*chain)[0] == b)) {
    return ViaStep::kKeep;
  }
  if (checked && !ChainFree(checker, a, *chain, c, stats)) return ViaStep::kKeep;
  return ViaStep::kReplace;
}

}  // namespace

bool PullTaut(const ObstacleView& view, const CollisionChecker& checker, bool checked,
              int max_passes, Polyline* path, TautStats* stats) {
  std::vector<Vec2> pts, chain;
  Polyline next;
  // Per via point, the neighbours it was last examined with when it stayed:
  // the same triangle gives the same answer, so a later pass skips it (the
  // last pass, which only confirms that nothing moves, costs almost nothing).
  struct Memo {
    Vec2 a = Vec2::Zero(), c = Vec2::Zero();  // Eigen leaves them uninitialised otherwise.
    bool kept = false;
  };
  std::vector<Memo> memo(path->size()), next_memo;
  for (int pass = 0; pass < max_passes; ++pass) {
    const Polyline& p = *path;
    if (p.size() <= 2) return true;
    ++stats->passes;
    next.clear();
    next_memo.clear();
    next.push_back(p[0]);
    next_memo.push_back({});
    bool changed = false;
    for (size_t k = 1; k + 1 < p.size(); ++k) {
      const Vec2 a = next.back();
      const Vec2& b = p[k];
      const Vec2& c = p[k + 1];
      if (b == a || b == c) {
        changed = true;
        continue;
      }
      const bool same_triangle = memo[k].kept && memo[k].a == a && memo[k].c == c;
      const ViaStep step = same_triangle
                               ? ViaStep::kKeep
                               : TightenVia(view, checker, checked, a, b, c, &pts, &chain, stats);
      if (step == ViaStep::kKeep) {
        next.push_back(b);
        next_memo.push_back({a, c, true});
        continue;
      }
      if (step == ViaStep::kReplace) {
        next.insert(next.end(), chain.begin(), chain.end());
        next_memo.resize(next.size());
      }
      changed = true;
    }
    next.push_back(p.back());
    next_memo.push_back({});
    path->swap(next);
    memo.swap(next_memo);
    if (!changed) return true;
  }
  return false;
}

}  // namespace dpnav::planning_internal
