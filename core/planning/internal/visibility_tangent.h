// The local geometry of visibility-graph nodes: which quadrants around a
// corner are blocked, and whether an edge leaving it is tangent ("taut").
//
// Around a point p the blocked set near p is a union of the four open
// quadrants (0 = +x+y, 1 = -x+y, 2 = -x-y, 3 = +x-y) and the four axis rays
// (0 = +x, 1 = +y, 2 = -x, 3 = -y; ray k and ray k+1 bound quadrant k). A
// shortest path can turn at p only around a blocked arc shorter than a half
// turn, and with axis-aligned obstacles that is a single blocked quadrant
// whose two bounding rays are free (a "tangent quadrant"; nodes of the
// visibility graph have exactly one blocked quadrant, since a ray between two
// blocked quadrants is blocked too under core/collision.h). A path
// through p that arrives from (or leaves towards) direction u wraps around
// tangent quadrant k only if the whole quadrant lies on one side of the line
// through p along u, touching at most the ray u itself: after rotating u by
// -90k degrees, (x > 0, y <= 0) or (x <= 0, y > 0). Only signs of u are used,
// and the signs of differences of doubles are exact, so the test is exact.
//
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_TANGENT_H_
#define DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_TANGENT_H_

#include <cstdint>

#include "core/planning/geometry.h"

namespace dpnav::planning_internal {

// Blocked quadrants and rays around one point, as bit sets (bit k = quadrant
// or ray k), plus whether the point is in some obstacle's open interior.
struct LocalBlocking {
  uint8_t quadrants = 0;
  uint8_t rays = 0;
  bool interior = false;

  // Adds a closed box (possibly unbounded) that may contain p: only boxes
  // whose closure contains p change anything.
  void AddBox(const Box& box, const Vec2& p) {
    if (!box.ContainsClosed(p)) return;
    const bool left = box.min.x() < p.x(), right = p.x() < box.max.x();
    const bool below = box.min.y() < p.y(), above = p.y() < box.max.y();
    quadrants |= Bits(right && above, left && above, left && below, right && below);
    rays |= Bits(right && below && above, left && right && above, left && below && above,
                 left && right && below);
    interior = interior || (left && right && below && above);
  }

  static uint8_t Bits(bool b0, bool b1, bool b2, bool b3) {
    return static_cast<uint8_t>((b0 ? 1 : 0) | (b1 ? 2 : 0) | (b2 ? 4 : 0) | (b3 ? 8 : 0));
  }

  // The tangent quadrants: blocked, with both bounding rays free.
  uint8_t TangentQuadrants() const {
    uint8_t out = 0;
    for (int k = 0; k < 4; ++k) {
      const bool ray_lo = (rays >> k) & 1, ray_hi = (rays >> ((k + 1) & 3)) & 1;
      if (((quadrants >> k) & 1) && !ray_lo && !ray_hi) out |= static_cast<uint8_t>(1 << k);
    }
    return out;
  }
};

// True when direction u (non-zero) leaving a node with tangent quadrants
// `quadrants` is tangent to one of them.
inline bool Taut(uint8_t quadrants, double ux, double uy) {
  for (int k = 0; k < 4; ++k) {
    if (((quadrants >> k) & 1) && ((ux > 0 && uy <= 0) || (ux <= 0 && uy > 0))) return true;
    // Rotate by -90 degrees for the next quadrant.
    const double t = ux;
    ux = uy;
    uy = -t;
  }
  return false;
}

inline bool Taut(uint8_t quadrants, const Vec2& u) { return Taut(quadrants, u.x(), u.y()); }

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_TANGENT_H_
