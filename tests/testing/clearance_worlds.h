// Test geometry for the clearance planners (clearance_plan_test,
// clearance_dial_test): a rectangle world's exact distance from a point to
// its obstacles and border, written here independently of core's
// MinClearance, the wall world those tests plan across, and a world prepared
// with its grown copy. Plain inline functions: thread-safe.
#ifndef DPNAV_TESTS_TESTING_CLEARANCE_WORLDS_H_
#define DPNAV_TESTS_TESTING_CLEARANCE_WORLDS_H_

#include <algorithm>
#include <cmath>
#include <memory>

#include "absl/status/statusor.h"
#include "core/planning/clearance_plan.h"
#include "core/planning/map.h"
#include "core/planning/prepared_map.h"

namespace dpnav::testing {

// The distance from p to the nearest obstacle box or the border (0 inside
// an obstacle or outside the world).
inline double RectDistance(const RectWorld& w, const Vec2& p) {
  double d = std::min({p.x(), w.width - p.x(), p.y(), w.height - p.y()});
  for (const Box& b : w.obstacles) {
    const double dx = std::max({b.min.x() - p.x(), 0.0, p.x() - b.max.x()});
    const double dy = std::max({b.min.y() - p.y(), 0.0, p.y() - b.max.y()});
    d = std::min(d, std::hypot(dx, dy));
  }
  return std::max(d, 0.0);
}

// A wall across a 100 x 60 plane at x in [48, 52], with a gap at y in
// [28, 32] (4 wide) and, with `wide_gap`, a second gap at y in [40, 58]
// (18 wide).
inline RectWorld GappedWall(bool wide_gap) {
  RectWorld w;
  w.width = 100;
  w.height = 60;
  w.obstacles.push_back({Vec2(48, 0), Vec2(52, 28)});
  if (wide_gap) {
    w.obstacles.push_back({Vec2(48, 32), Vec2(52, 40)});
    w.obstacles.push_back({Vec2(48, 58), Vec2(52, 60)});
  } else {
    w.obstacles.push_back({Vec2(48, 32), Vec2(52, 60)});
  }
  return w;
}

// `w` prepared as it is and grown by c (ClearanceMap), as the clearance
// planners take them; null pointers when either fails.
struct ClearanceMaps {
  std::shared_ptr<const PreparedMap> base, grown;
};
inline ClearanceMaps PrepareForClearance(const RectWorld& w, double c) {
  ClearanceMaps m;
  auto base = PreparedMap::Create(w, {});
  auto cmap = ClearanceMap(w, c);
  if (!base.ok() || !cmap.ok()) return m;
  auto grown = PreparedMap::Create(*cmap, {});
  if (!grown.ok()) return m;
  m.base = *base;
  m.grown = *grown;
  return m;
}

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_CLEARANCE_WORLDS_H_
