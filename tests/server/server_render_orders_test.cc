// RenderPath's order fields over gRPC on a real server (loopback): the
// picture of the wall map with two waypoints (a disc and an ellipse), a
// turning radius and the clearance point has, read back with expat, one
// circle.waypoint and one ellipse.deviation per waypoint with the world radii
// times the scale, the tour drawn as a path, arcs of the asked radius and the
// least-clearance point, which lies on a corner of the box the tour wraps
// (clearance 0); bad order fields are INVALID_ARGUMENT.
#include <cmath>
#include <string>

#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/svg_check.h"

namespace dpnav::server::testing {
namespace {

v1::Waypoint Via(double x, double y, double rx, double ry) {
  v1::Waypoint w;
  *w.mutable_position() = P(x, y);
  w.set_deviation_x(rx);
  w.set_deviation_y(ry);
  return w;
}

TEST(ServerRenderOrders, DrawsWaypointsDeviationsArcsAndClearance) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::RenderPathRequest req;
  req.set_map_id(id);
  *req.mutable_start() = P(10, 50);
  *req.mutable_goal() = P(90, 50);
  req.set_size_px(400);  // 4 px per world unit on the 100 x 100 map.
  *req.add_waypoints() = Via(50, 90, 5, 5);
  *req.add_waypoints() = Via(80, 90, 6, 3);
  req.set_turning_radius(4);
  req.set_show_clearance(true);
  v1::RenderPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub->RenderPath(ctx.get(), req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  const dpnav::testing::ParsedSvg svg = dpnav::testing::ParseSvgText(resp.image());
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("waypoint"), 2u);
  ASSERT_EQ(svg.Count("deviation"), 2u);
  EXPECT_DOUBLE_EQ(std::stod(svg.by_class.at("deviation")[0].at("rx")), 20);
  EXPECT_DOUBLE_EQ(std::stod(svg.by_class.at("deviation")[1].at("rx")), 24);
  EXPECT_DOUBLE_EQ(std::stod(svg.by_class.at("deviation")[1].at("ry")), 12);
  bool tour = false;
  for (const auto& p : svg.by_class.at("path")) tour = tour || p.at("data-label") == "tour";
  EXPECT_TRUE(tour);
  ASSERT_GE(svg.Count("arc"), 1u);
  for (const auto& a : svg.by_class.at("arc")) EXPECT_DOUBLE_EQ(std::stod(a.at("data-radius")), 4);
  ASSERT_EQ(svg.Count("min-clearance"), 1u);
  EXPECT_EQ(std::stod(svg.by_class.at("min-clearance")[0].at("data-clearance")), 0);
}

TEST(ServerRenderOrders, BadOrderFieldsAreInvalidArgument) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  for (int k = 0; k < 3; ++k) {
    v1::RenderPathRequest req;
    req.set_map_id(id);
    *req.mutable_start() = P(10, 50);
    *req.mutable_goal() = P(90, 50);
    if (k == 0) *req.add_waypoints() = Via(50, 90, 5, 0);  // Half-zero ellipse.
    if (k == 1) req.set_turning_radius(-2);
    if (k == 2) req.set_start_heading(std::nan(""));
    v1::RenderPathResponse resp;
    auto ctx = Ctx();
    EXPECT_EQ(stub->RenderPath(ctx.get(), req, &resp).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT)
        << k;
  }
}

}  // namespace
}  // namespace dpnav::server::testing
