// What the skeleton graph's build (skeleton_graph_build.cc) and its queries
// (skeleton_graph.cc) share: the spatial index's block size and the chain
// simplification both the arcs and the query walks use.
//
// Constants and pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_SKELETON_SHARED_H_
#define DPNAV_CORE_PLANNING_INTERNAL_SKELETON_SHARED_H_

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "core/planning/collision.h"
#include "core/planning/geometry.h"

namespace dpnav::planning_internal {

inline constexpr int kBlock = 16;  // Cells per side of a spatial-index block.
inline constexpr double kInf = std::numeric_limits<double>::infinity();
// The 8-neighbourhood of a pixel, in the order the tracing walks it.
inline constexpr int kDi[8] = {0, 1, 1, 1, 0, -1, -1, -1};
inline constexpr int kDj[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

inline double PointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(d) / len2, 0.0, 1.0);
  return (p - (a + t * d)).norm();
}

// Douglas-Peucker over points pt(0..n-1) where consecutive points are joined
// by free segments: a range is replaced by its chord only when every point is
// within `eps` of it AND the chord is free; otherwise it is split at the
// farthest point. Appends the kept indices after 0, up to n - 1, in order.
template <class PointFn>
void SimplifyChain(PointFn pt, uint32_t n, double eps, const CollisionChecker& checker,
                   std::vector<uint32_t>* keep, uint64_t* checks) {
  if (n < 2) return;
  std::vector<std::pair<uint32_t, uint32_t>> stack;
  stack.push_back({0, n - 1});
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b - a >= 2) {
      const Vec2 pa = pt(a), pb = pt(b);
      double worst = -1;
      uint32_t split = a + (b - a) / 2;
      for (uint32_t k = a + 1; k < b; ++k) {
        const double d = PointSegmentDistance(pt(k), pa, pb);
        if (d > worst) {
          worst = d;
          split = k;
        }
      }
      bool accept = false;
      if (worst <= eps) {
        ++*checks;
        accept = checker.SegmentFree(pa, pb);
        if (!accept && worst <= 0) split = a + (b - a) / 2;
      }
      if (!accept) {
        stack.push_back({split, b});
        stack.push_back({a, split});
        continue;
      }
    }
    keep->push_back(b);
  }
}

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_SKELETON_SHARED_H_
