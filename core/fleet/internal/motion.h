// Closed forms for discs moving linearly in time: the closest approach of
// two linear motions over their common time span, and the open time interval
// in which a moving disc comes too close to a fixed point.
//
// Pure functions: thread-safe.
#ifndef DPNAV_CORE_FLEET_INTERNAL_MOTION_H_
#define DPNAV_CORE_FLEET_INTERNAL_MOTION_H_

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/planning/geometry.h"

namespace dpnav::fleet_internal {

inline constexpr double kForever = std::numeric_limits<double>::infinity();

// A robot moving from a (at t0) to b (at t1) at constant speed, or waiting at
// a when a == b; t1 = kForever (with a == b) is a robot parked at its goal.
struct TimedSegment {
  Vec2 a{0, 0};
  Vec2 b{0, 0};
  double t0 = 0;
  double t1 = 0;
  double radius = 0;
  int robot = -1;

  Vec2 Velocity() const {
    return (t1 > t0 && std::isfinite(t1)) ? Vec2((b - a) / (t1 - t0)) : Vec2(0, 0);
  }
};

// The least distance between a point moving from p (at s) to q (at s + dur)
// and the robot of `seg`, over the times both are defined; kForever when the
// time spans do not meet.
inline double ClosestApproach(const Vec2& p, const Vec2& q, double s, double dur,
                              const TimedSegment& seg) {
  const double lo = std::max(s, seg.t0);
  const double hi = std::min(s + dur, seg.t1);
  if (lo > hi) return kForever;
  const Vec2 va = dur > 0 ? Vec2((q - p) / dur) : Vec2(0, 0);
  const Vec2 vb = seg.Velocity();
  const Vec2 d0 = (p + va * (lo - s)) - (seg.a + vb * (lo - seg.t0));
  const Vec2 w = va - vb;
  const double ww = w.squaredNorm();
  double x = 0;
  if (ww > 0) x = std::clamp(-d0.dot(w) / ww, 0.0, hi - lo);
  return (d0 + w * x).norm();
}

// The open interval (lo, hi) of times in which the robot of `seg` is closer
// than `clearance` to the fixed point v; false when there is none.
inline bool PointConflict(const Vec2& v, double clearance, const TimedSegment& seg, double* lo,
                          double* hi) {
  const Vec2 d0 = seg.a - v;
  const Vec2 w = seg.Velocity();
  const double A = w.squaredNorm();
  const double B = d0.dot(w);
  const double C = d0.squaredNorm() - clearance * clearance;
  double s1, s2;
  if (A == 0) {
    if (C >= 0) return false;
    s1 = 0;
    s2 = seg.t1 - seg.t0;
  } else {
    const double disc = B * B - A * C;
    if (disc <= 0) return false;
    const double root = std::sqrt(disc);
    s1 = std::max((-B - root) / A, 0.0);
    s2 = std::min((-B + root) / A, seg.t1 - seg.t0);
  }
  if (!(s1 < s2)) return false;
  *lo = seg.t0 + s1;
  *hi = seg.t0 + s2;
  return true;
}

}  // namespace dpnav::fleet_internal

#endif  // DPNAV_CORE_FLEET_INTERNAL_MOTION_H_
