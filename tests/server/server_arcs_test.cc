// PlanPath with a turning radius through the real server on loopback: the
// answer's arcs rebuilt here and checked against the wall map's own geometry
// (every arc sampled densely outside the box and inside the plane, tangent
// continuity at every joint, radius R, the start heading met at the start),
// the driven length summed here; bad radii and headings refused with
// INVALID_ARGUMENT. And min_clearance: kept outside the reported fallback
// passages by the test's own distance, each passage keeping less.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

// The wall map's box (server_test_util.h) and plane.
bool InsideWallBox(double x, double y) { return x > 40 && x < 60 && y > 20 && y < 80; }
bool InPlane(double x, double y) { return x >= 0 && x <= 100 && y >= 0 && y <= 100; }

struct Dir2 {
  double x, y;
};
Dir2 ArcTangent(const v1::PathArc& a, double angle) {
  const double s = a.sweep() >= 0 ? 1 : -1;
  return {-s * std::sin(angle), s * std::cos(angle)};
}

TEST(ServerArcs, CornersBecomeFreeArcsAndTheStartHeadingIsMet) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  const double radius = 6;
  req.set_turning_radius(radius);
  req.set_start_heading(-std::numbers::pi / 2);  // Facing south; the path leaves north-east.
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPath(ctx.get(), req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  EXPECT_TRUE(resp.start_heading_honoured());
  EXPECT_EQ(resp.kept_corners_size(), 0);
  ASSERT_GE(resp.arcs_size(), 3);  // The start's turn and the box's two corners.
  double x = 10, y = 50, length = 0;
  Dir2 dir{0, -1};
  for (const v1::PathArc& a : resp.arcs()) {
    EXPECT_DOUBLE_EQ(a.radius(), radius);
    const double sx = a.centre().x() + radius * std::cos(a.start_angle());
    const double sy = a.centre().y() + radius * std::sin(a.start_angle());
    const double seg = std::hypot(sx - x, sy - y);
    if (seg > 1e-9) {
      EXPECT_NEAR((sx - x) / seg, dir.x, 1e-6);
      EXPECT_NEAR((sy - y) / seg, dir.y, 1e-6);
    }
    const Dir2 in = ArcTangent(a, a.start_angle());
    EXPECT_NEAR(in.x, seg > 1e-9 ? (sx - x) / seg : dir.x, 1e-6);
    EXPECT_NEAR(in.y, seg > 1e-9 ? (sy - y) / seg : dir.y, 1e-6);
    for (int i = 0; i <= 2000; ++i) {
      const double t = a.start_angle() + a.sweep() * i / 2000;
      const double px = a.centre().x() + radius * std::cos(t);
      const double py = a.centre().y() + radius * std::sin(t);
      EXPECT_FALSE(InsideWallBox(px, py)) << px << " " << py;
      EXPECT_TRUE(InPlane(px, py)) << px << " " << py;
    }
    length += seg + radius * std::abs(a.sweep());
    const double end = a.start_angle() + a.sweep();
    x = a.centre().x() + radius * std::cos(end);
    y = a.centre().y() + radius * std::sin(end);
    dir = ArcTangent(a, end);
  }
  length += std::hypot(90 - x, 50 - y);
  EXPECT_NEAR((90 - x) / std::hypot(90 - x, 50 - y), dir.x, 1e-6);
  EXPECT_NEAR(resp.driven_length(), length, 1e-6);
  EXPECT_GT(resp.driven_length(), resp.length());
}

// The distance from (x, y) to the wall box and the plane's border.
double WallDistance(double x, double y) {
  const double dx = std::max({40 - x, 0.0, x - 60}), dy = std::max({20 - y, 0.0, y - 80});
  return std::min({std::hypot(dx, dy), x, 100 - x, y, 100 - y});
}

TEST(ServerArcs, MinClearanceIsKeptOutsideTheReportedPassages) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  // 5 fits everywhere (the start is 10 off the border, the ways past the box
  // are 20 wide); 15 fits neither at the start nor past the box.
  for (double c : {5.0, 15.0}) {
    v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
    req.set_min_clearance(c);
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub->PlanPath(ctx.get(), req, &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
    EXPECT_EQ(resp.clearance_fallbacks_size() == 0, c == 5.0) << c;
    double outside = std::numeric_limits<double>::infinity();
    for (int i = 0; i + 1 < resp.path_size(); ++i) {
      bool in_passage = false;
      for (const v1::ClearancePassage& f : resp.clearance_fallbacks()) {
        in_passage = in_passage || (i >= f.first_vertex() && i < f.last_vertex());
      }
      const v1::Point a = resp.path(i), b = resp.path(i + 1);
      for (int k = 0; k <= 1000; ++k) {
        const double d =
            WallDistance(a.x() + (b.x() - a.x()) * k / 1000, a.y() + (b.y() - a.y()) * k / 1000);
        EXPECT_GE(d, 0);
        if (!in_passage) outside = std::min(outside, d);
      }
    }
    EXPECT_GE(outside, c - 1e-9);
    for (const v1::ClearancePassage& f : resp.clearance_fallbacks()) EXPECT_LT(f.clearance(), c);
    if (c == 5.0) {
      EXPECT_GE(resp.min_clearance(), c - 1e-9);
    }
  }
}

TEST(ServerArcs, BadRadiusOrHeadingIsInvalidArgument) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
    if (k == 0) req.set_turning_radius(-1);
    if (k == 1) req.set_turning_radius(nan);
    if (k == 2) req.set_turning_radius(inf);
    if (k == 3) req.set_start_heading(inf);
    if (k == 4) req.set_min_clearance(-1);
    if (k == 5) req.set_min_clearance(nan);
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    EXPECT_EQ(stub->PlanPath(ctx.get(), req, &resp).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT)
        << k;
  }
}

}  // namespace
}  // namespace dpnav::server
