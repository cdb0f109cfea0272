// PlanPath with a turning radius through the real server on loopback: the
// answer's arcs rebuilt here and checked against the wall map's own geometry
// (every arc sampled densely outside the box and inside the plane, tangent
// continuity at every joint, radius R, the start heading met at the start),
// the driven length summed here; bad radii and headings refused with
// INVALID_ARGUMENT. And min_clearance: kept outside the reported fallback
// passages by the test's own distance, each passage keeping less; a tour
// with it falls back at its narrow gap only, every waypoint still visited.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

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

// A 100 x 60 plane with a wall x in [48, 52] and a gap y in [28, 32] in it.
v1::Map GapMap() {
  v1::Map m;
  m.set_name("gap");
  v1::RectWorld* w = m.mutable_rect_world();
  w->set_width(100);
  w->set_height(60);
  for (double lo : {0.0, 32.0}) {
    v1::Rectangle* r = w->add_obstacles();
    r->set_min_x(48);
    r->set_min_y(lo);
    r->set_max_x(52);
    r->set_max_y(lo + 28);
  }
  return m;
}

double GapDistance(double x, double y) {
  double d = std::min({x, 100 - x, y, 60 - y});
  for (double lo : {0.0, 32.0}) {
    const double dx = std::max({48 - x, 0.0, x - 52}), dy = std::max({lo - y, 0.0, y - lo - 28});
    d = std::min(d, std::hypot(dx, dy));
  }
  return std::max(d, 0.0);
}

// A free segment's least distance to the walls and the border: the border's
// at an end, a wall's at an end or at one of its corners.
double GapSegmentDistance(const v1::Point& a, const v1::Point& b) {
  double d = std::min(GapDistance(a.x(), a.y()), GapDistance(b.x(), b.y()));
  const double ex = b.x() - a.x(), ey = b.y() - a.y(), l2 = ex * ex + ey * ey;
  for (double qx : {48.0, 52.0}) {
    for (double qy : {0.0, 28.0, 32.0, 60.0}) {
      const double t =
          l2 > 0 ? std::clamp(((qx - a.x()) * ex + (qy - a.y()) * ey) / l2, 0.0, 1.0) : 0;
      d = std::min(d, std::hypot(a.x() + t * ex - qx, a.y() + t * ey - qy));
    }
  }
  return d;
}

// The first parameter t >= from of segment a-b inside the disc, or -1.
double EntersDisc(const v1::Point& a, const v1::Point& b, double cx, double cy, double r,
                  double from) {
  const double ux = a.x() - cx, uy = a.y() - cy, dx = b.x() - a.x(), dy = b.y() - a.y();
  const double qa = dx * dx + dy * dy, qb = 2 * (ux * dx + uy * dy);
  const double qc = ux * ux + uy * uy - r * r * (1 + 1e-9);
  if (qa == 0) return qc <= 0 ? from : -1;
  const double disc = qb * qb - 4 * qa * qc;
  if (disc < 0) return -1;
  const double t0 = std::max(0.0, (-qb - std::sqrt(disc)) / (2 * qa));
  const double t1 = std::min(1.0, (-qb + std::sqrt(disc)) / (2 * qa));
  return t0 <= t1 && t1 >= from ? std::max(t0, from) : -1;
}

TEST(ServerArcs, MinClearanceTourFallsBackOnlyAtTheNarrowGap) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, GapMap());
  const double c = 5;
  v1::PlanPathRequest req = PlanRequest(id, P(20, 30), P(80, 30), v1::PLANNER_DP_PLUS);
  const double discs[2][3] = {{30, 50, 3}, {70, 10, 3}};
  for (const auto& d : discs) {
    v1::Waypoint* w = req.add_waypoints();
    *w->mutable_position() = P(d[0], d[1]);
    w->set_allowed_deviation(d[2]);
  }
  req.set_min_clearance(c);
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPath(ctx.get(), req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  EXPECT_EQ(resp.waypoints_reached(), 2);
  // Both discs, in order, then the goal.
  int visited = 0;
  for (int i = 0; i + 1 < resp.path_size() && visited < 2; ++i) {
    double t = 0;
    while (visited < 2) {
      t = EntersDisc(resp.path(i), resp.path(i + 1), discs[visited][0], discs[visited][1],
                     discs[visited][2], t);
      if (t < 0) break;
      ++visited;
    }
  }
  EXPECT_EQ(visited, 2);
  EXPECT_EQ(resp.path(resp.path_size() - 1).x(), 80);
  EXPECT_EQ(resp.path(resp.path_size() - 1).y(), 30);
  ASSERT_GE(resp.clearance_fallbacks_size(), 1);
  std::vector<char> in_passage(resp.path_size(), 0);
  double passage_length = 0;
  for (const v1::ClearancePassage& f : resp.clearance_fallbacks()) {
    ASSERT_GE(f.first_vertex(), 0);
    ASSERT_LT(f.first_vertex(), f.last_vertex());
    ASSERT_LT(f.last_vertex(), resp.path_size());
    double least = std::numeric_limits<double>::infinity();
    for (int v = f.first_vertex(); v < f.last_vertex(); ++v) {
      in_passage[v] = 1;
      least = std::min(least, GapSegmentDistance(resp.path(v), resp.path(v + 1)));
      passage_length += std::hypot(resp.path(v + 1).x() - resp.path(v).x(),
                                   resp.path(v + 1).y() - resp.path(v).y());
    }
    EXPECT_NEAR(f.clearance(), least, 1e-6);
    EXPECT_LT(f.clearance(), c);
  }
  // The gap's stretch (the wall grown by c is 14 thick), not the whole tour.
  EXPECT_LT(passage_length, 30);
  EXPECT_GT(resp.length(), 3 * passage_length);
  for (int i = 0; i + 1 < resp.path_size(); ++i) {
    if (in_passage[i]) continue;
    EXPECT_GE(GapSegmentDistance(resp.path(i), resp.path(i + 1)), c - 1e-6) << i;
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
