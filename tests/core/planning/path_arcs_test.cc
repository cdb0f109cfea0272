// FitArcs against the test's own reading of its answer: the driven curve is
// rebuilt from the arcs' centres, radii and angles, then checked for tangent
// continuity (every segment along the tangents of the arcs it joins),
// curvature (every arc of radius R), freedom (arcs sampled densely, each
// sample and each tangent segment through the brute-force checker of
// testing/brute_force.h), the headings, and the driven length.
#include "core/planning/path_arcs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

constexpr double kPi = std::numbers::pi;

Vec2 OnCircle(const PathArc& a, double angle) {
  return a.centre + a.radius * Vec2(std::cos(angle), std::sin(angle));
}
// The unit direction of travel along the arc at `angle`.
Vec2 TangentAt(const PathArc& a, double angle) {
  const double s = a.sweep >= 0 ? 1 : -1;
  return s * Vec2(-std::sin(angle), std::cos(angle));
}

struct Checked {
  double length = 0;
  int arcs = 0;
};

// Checks the curve and returns its length by the test's own sums.
Checked CheckCurve(const Map& map, const Polyline& path, const ArcPath& ap, double radius,
                   double start_heading, double goal_heading) {
  Checked out;
  const Box b = MapBounds(map);
  const double scale = std::max(b.Width(), b.Height());
  const double tol = 1e-6 * scale;
  Vec2 at = path.front();
  bool have_dir = false;
  Vec2 dir(0, 0);  // Direction of travel at `at`, when smooth there.
  if (std::isfinite(start_heading) && ap.start_heading_honoured) {
    dir = Vec2(std::cos(start_heading), std::sin(start_heading));
    have_dir = true;
  }
  auto segment = [&](const Vec2& to) {
    const Vec2 d = to - at;
    EXPECT_TRUE(testing::BruteSegmentFree(map, at, to)) << at.transpose() << " " << to.transpose();
    if (d.norm() > tol) {
      if (have_dir) {
        EXPECT_NEAR((d.normalized() - dir).norm(), 0, 1e-6);
      }
      dir = d.normalized();
      have_dir = true;
    }
    out.length += d.norm();
    at = to;
  };
  for (const PathArc& a : ap.arcs) {
    if (a.radius == 0) {  // A sharp corner: allowed only when reported.
      segment(a.centre);
      have_dir = false;
      EXPECT_TRUE(std::find(ap.kept_corners.begin(), ap.kept_corners.end(), a.first_vertex) !=
                  ap.kept_corners.end());
      continue;
    }
    EXPECT_DOUBLE_EQ(a.radius, radius);  // Curvature exactly 1/R.
    segment(OnCircle(a, a.start_angle));
    if (have_dir) {
      EXPECT_NEAR((TangentAt(a, a.start_angle) - dir).norm(), 0, 1e-6);
    }
    const int n =
        std::max(8, static_cast<int>(std::ceil(std::abs(a.sweep) * a.radius / (1e-3 * scale))));
    for (int i = 0; i <= n; ++i) {
      const Vec2 p = OnCircle(a, a.start_angle + a.sweep * i / n);
      EXPECT_TRUE(testing::BrutePointFree(map, p)) << p.transpose();
    }
    EXPECT_LT(std::abs(a.sweep), 2 * kPi);
    out.length += a.radius * std::abs(a.sweep);
    at = OnCircle(a, a.start_angle + a.sweep);
    dir = TangentAt(a, a.start_angle + a.sweep);
    have_dir = true;
    ++out.arcs;
  }
  if (std::isfinite(goal_heading) && ap.goal_heading_honoured) {
    EXPECT_NEAR((at - path.back()).norm(), 0, tol);
    EXPECT_NEAR((dir - Vec2(std::cos(goal_heading), std::sin(goal_heading))).norm(), 0, 1e-6);
  }
  segment(path.back());
  EXPECT_NEAR(out.length, ap.length, 1e-9 * scale);
  return out;
}

TEST(PathArcsTest, AroundOneBoxEveryCornerGetsAnArc) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  w.obstacles.push_back({Vec2(40, 40), Vec2(60, 60)});
  // The taut path from below-left to above-right around the box's lower
  // right corner, then (a second path) wrapping two corners.
  const Polyline one = {Vec2(10, 20), Vec2(60, 40), Vec2(90, 90)};
  const Polyline two = {Vec2(50, 10), Vec2(60, 40), Vec2(60, 60), Vec2(50, 90)};
  for (const Polyline& path : {one, two}) {
    for (double r : {1.0, 4.0, 9.0}) {
      ArcOptions o;
      o.turning_radius = r;
      auto prepared = PreparedMap::Create(w, {});
      ASSERT_TRUE(prepared.ok());
      auto ap = FitArcs(w, (*prepared)->checker(), path, o);
      ASSERT_TRUE(ap.ok()) << ap.status();
      EXPECT_TRUE(ap->kept_corners.empty()) << "r " << r;
      const Checked c = CheckCurve(w, path, *ap, r, o.start_heading, o.goal_heading);
      EXPECT_GE(c.arcs, 1);
      // Going around the corners on the outside is longer than the taut path.
      EXPECT_GT(c.length, PathLength(path) - 1e-9);
    }
  }
}

TEST(PathArcsTest, HeadingsAreHonouredInTheOpen) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  const Polyline path = {Vec2(50, 50), Vec2(80, 50)};
  ArcOptions o;
  o.turning_radius = 5;
  o.start_heading = kPi;     // Facing away from the goal.
  o.goal_heading = kPi / 2;  // Arriving northwards.
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  auto ap = FitArcs(w, (*prepared)->checker(), path, o);
  ASSERT_TRUE(ap.ok()) << ap.status();
  EXPECT_TRUE(ap->start_heading_honoured);
  EXPECT_TRUE(ap->goal_heading_honoured);
  ASSERT_GE(ap->arcs.size(), 2u);
  EXPECT_NEAR((OnCircle(ap->arcs.front(), ap->arcs.front().start_angle) - path.front()).norm(), 0,
              1e-9);
  CheckCurve(w, path, *ap, o.turning_radius, o.start_heading, o.goal_heading);
  EXPECT_GT(ap->length, 30);  // Longer than the straight line.
}

TEST(PathArcsTest, TooTightCornersAreKeptAndReported) {
  // An L corridor 2 wide: no arc of radius 50 turning 90 degrees fits in it
  // (it would bulge 50 (1 - cos 45) > 14 off its chord), so the corner must
  // stay sharp.
  RectWorld w;
  w.width = 40;
  w.height = 40;
  w.obstacles.push_back({Vec2(0, 2), Vec2(38, 40)});
  const Polyline path = {Vec2(1, 1), Vec2(38, 2), Vec2(39, 39)};
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  ArcOptions o;
  o.turning_radius = 50;
  o.start_heading = 0;
  auto ap = FitArcs(w, (*prepared)->checker(), path, o);
  ASSERT_TRUE(ap.ok()) << ap.status();
  ASSERT_EQ(ap->kept_corners.size(), 1u);
  EXPECT_EQ(ap->kept_corners[0], 1);
  CheckCurve(w, path, *ap, o.turning_radius, o.start_heading, o.goal_heading);
}

void CheckPlannedPaths(const Map& map, uint64_t seed, int* corners, int* arcs) {
  auto prepared = PreparedMap::Create(map, {});
  ASSERT_TRUE(prepared.ok());
  std::mt19937_64 rng(seed);
  const Box b = MapBounds(map);
  for (int q = 0; q < 4; ++q) {
    auto s = testing::RandomFreePoint(map, rng);
    auto g = testing::RandomFreePoint(map, rng);
    if (!s || !g) continue;
    PlanRequest req;
    req.start = *s;
    req.goal = *g;
    const PlanResult r = Plan(**prepared, req);
    if (!r.ok() || r.path.size() < 2) continue;
    ArcOptions o;
    o.turning_radius =
        std::uniform_real_distribution<double>(0.01, 0.2)(rng) * std::max(b.Width(), b.Height());
    if (q % 2 == 1) {
      o.start_heading = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
      o.goal_heading = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
    }
    auto ap = FitArcs(map, (*prepared)->checker(), r.path, o);
    ASSERT_TRUE(ap.ok()) << ap.status();
    const Checked c =
        CheckCurve(map, r.path, *ap, o.turning_radius, o.start_heading, o.goal_heading);
    *corners += static_cast<int>(r.path.size()) - 2;
    *arcs += c.arcs;
  }
}

TEST(PathArcsTest, PlannedPathsOnRandomMapsStayFreeAndSmooth) {
  int corners = 0, arcs = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    CheckPlannedPaths(testing::RandomRectWorld(seed), seed, &corners, &arcs);
    testing::RandomGridOptions o;
    o.min_size = 8;
    o.max_size = 20;
    CheckPlannedPaths(testing::RandomGrid(seed, o), seed + 100, &corners, &arcs);
  }
  EXPECT_GT(corners, 50);
  EXPECT_GT(arcs, 20);  // Arcs are found, not only sharp fallbacks.
}

TEST(PathArcsTest, BadInput) {
  RectWorld w;
  w.width = 10;
  w.height = 10;
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  const Polyline path = {Vec2(1, 1), Vec2(9, 9)};
  for (double r : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    ArcOptions o;
    o.turning_radius = r;
    EXPECT_EQ(FitArcs(w, (*prepared)->checker(), path, o).status().code(),
              absl::StatusCode::kInvalidArgument);
  }
  ArcOptions o;
  o.turning_radius = 1;
  EXPECT_EQ(FitArcs(w, (*prepared)->checker(), {}, o).status().code(),
            absl::StatusCode::kInvalidArgument);
  o.start_heading = INFINITY;
  EXPECT_EQ(FitArcs(w, (*prepared)->checker(), path, o).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace dpnav
