// Headings and arrival times against closed forms and a step-by-step
// simulation of the rest-to-rest profile (accelerate at a while below v and
// not yet at the braking distance, then brake).
#include "core/planning/path_timing.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "gtest/gtest.h"

namespace dpnav {
namespace {

// Simulated time to drive `length` from rest to rest.
double Simulate(double length, double v, double a) {
  const double dt = 1e-5;
  double x = 0, s = 0, t = 0;
  while (x < length) {
    const double brake = s * s / (2 * a);
    if (length - x <= brake + 1e-12) {
      s = std::max(s - a * dt, 1e-9);
    } else {
      s = std::min(v, s + a * dt);
    }
    x += s * dt;
    t += dt;
  }
  return t;
}

TEST(PathTimingTest, TrapezoidAndTriangleMatchSimulation) {
  for (double len : {0.2, 1.0, 3.9, 4.0, 10.0, 37.5}) {
    EXPECT_NEAR(SegmentTime(len, 2, 1), Simulate(len, 2, 1), 2e-2) << len;
  }
  EXPECT_DOUBLE_EQ(SegmentTime(10, 2, 1), 7);  // 2 s up, 3 s cruise, 2 s down.
  EXPECT_DOUBLE_EQ(SegmentTime(1, 2, 1), 2);   // Triangle: 2 sqrt(L / a).
  EXPECT_DOUBLE_EQ(SegmentTime(10, 2, 0), 5);  // No acceleration limit.
}

TEST(PathTimingTest, ArrivalsAddUpAndStopAtCorners) {
  const Polyline path = {Vec2(0, 0), Vec2(10, 0), Vec2(10, 1)};
  auto t = TimePath(path, 2, 1);
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->arrival_s.size(), 3u);
  EXPECT_DOUBLE_EQ(t->arrival_s[0], 0);
  EXPECT_DOUBLE_EQ(t->arrival_s[1], 7);
  EXPECT_DOUBLE_EQ(t->arrival_s[2], 9);
  EXPECT_DOUBLE_EQ(t->eta_s, 9);
  EXPECT_FALSE(TimePath(path, 0, 1).ok());
  EXPECT_FALSE(TimePath(path, std::nan(""), 1).ok());
  EXPECT_FALSE(TimePath(path, 1, -1).ok());
}

TEST(PathTimingTest, HeadingsAreSegmentDirections) {
  const Polyline path = {Vec2(0, 0), Vec2(10, 0), Vec2(10, 0), Vec2(10, 5)};
  const auto h = PathHeadings(path, std::numeric_limits<double>::quiet_NaN());
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(h[0], 0);
  EXPECT_DOUBLE_EQ(h[1], std::numbers::pi / 2);  // The zero-length one takes the next.
  EXPECT_DOUBLE_EQ(h[2], std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(h[3], std::numbers::pi / 2);
  const auto g = PathHeadings(path, 1.0);
  EXPECT_DOUBLE_EQ(g[3], 1.0);
}

}  // namespace
}  // namespace dpnav
