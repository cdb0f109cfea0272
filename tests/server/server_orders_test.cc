// PlanPath's order fields through the real server on loopback: a tour with a
// waypoint's disc answered with the closed-form optimum, headings, arrival
// times and the ETA of a constant speed, the clearance against a distance
// computed here; an unreachable waypoint's partial answer; bad order fields
// refused with INVALID_ARGUMENT before any planning.
#include <cmath>
#include <limits>

#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

v1::Waypoint Via(double x, double y, double r) {
  v1::Waypoint w;
  *w.mutable_position() = P(x, y);
  w.set_allowed_deviation(r);
  return w;
}

// The wall map: a box [40, 60] x [20, 80] on a 100 x 100 plane. From (10, 50)
// to (90, 50) through the disc of radius 5 around (50, 90): over the box's
// top corners, touching the disc at its lowest point (50, 85) by symmetry.
TEST(ServerOrders, TourThroughADiscWithTimesAndClearance) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  *req.add_waypoints() = Via(50, 90, 5);
  req.set_speed(2);
  req.set_goal_heading(1.5);
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPath(ctx.get(), req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  const double want = 2 * std::hypot(30.0, 30.0) + 2 * std::hypot(10.0, 5.0);
  EXPECT_NEAR(resp.length(), want, 1e-6);
  EXPECT_EQ(resp.waypoints_reached(), 1);
  bool touched = false;
  for (const v1::Point& p : resp.path()) {
    touched = touched || std::hypot(p.x() - 50, p.y() - 90) <= 5 + 1e-6;
  }
  EXPECT_TRUE(touched);
  ASSERT_EQ(resp.headings_size(), resp.path_size());
  EXPECT_DOUBLE_EQ(resp.headings(resp.headings_size() - 1), 1.5);
  EXPECT_NEAR(resp.headings(0), std::atan2(30.0, 30.0), 1e-9);
  ASSERT_EQ(resp.arrival_s_size(), resp.path_size());
  EXPECT_NEAR(resp.eta_s(), resp.length() / 2, 1e-9);
  // The path runs over the box's top corners: clearance 0 at one of them.
  EXPECT_EQ(resp.min_clearance(), 0);
  const double at_x = resp.min_clearance_at().x(), at_y = resp.min_clearance_at().y();
  EXPECT_NEAR(std::min(std::hypot(at_x - 40, at_y - 80), std::hypot(at_x - 60, at_y - 80)), 0,
              1e-9);
}

TEST(ServerOrders, UnreachableWaypointAnswersThePartialPath) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  *req.add_waypoints() = Via(20, 90, 0);
  *req.add_waypoints() = Via(50, 50, 0);  // Inside the box.
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  ASSERT_TRUE(stub->PlanPath(ctx.get(), req, &resp).ok());
  EXPECT_EQ(resp.outcome(), v1::OUTCOME_NO_PATH);
  EXPECT_EQ(resp.waypoints_reached(), 1);
  ASSERT_GE(resp.path_size(), 2);
  EXPECT_EQ(resp.path(resp.path_size() - 1).x(), 20);
  EXPECT_EQ(resp.path(resp.path_size() - 1).y(), 90);
}

TEST(ServerOrders, BadOrderFieldsAreInvalidArgument) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  const v1::PlanPathRequest base = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  auto code = [&](const v1::PlanPathRequest& r) {
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    return stub->PlanPath(ctx.get(), r, &resp).error_code();
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  v1::PlanPathRequest r = base;
  *r.add_waypoints() = Via(nan, 1, 0);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  *r.add_waypoints() = Via(20, 90, -1);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  v1::Waypoint half = Via(20, 90, 0);
  half.set_deviation_x(2);
  *r.add_waypoints() = half;
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  for (int k = 0; k < 257; ++k) *r.add_waypoints() = Via(20, 90, 0);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.set_speed(-1);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.set_acceleration(std::numeric_limits<double>::infinity());
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  r.set_goal_heading(nan);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = base;
  for (int k = 0; k < 256; ++k) *r.add_waypoints() = Via(20, 90, 0);
  EXPECT_EQ(code(r), grpc::StatusCode::OK);
}

}  // namespace
}  // namespace dpnav::server
