// The order layer of RenderSvg: waypoints, their deviation discs and
// ellipses, the arcs of a driven path and the least-clearance point, read
// back from the SVG with expat and checked in closed form: ellipse radii and
// arc radii are the world radii times the documented scale (size_px over the
// map's longer side), each arc's chord in pixels is 2 R sin(|sweep| / 2)
// times the scale, and the large-arc flag says whether |sweep| > pi.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/planning/path_arcs.h"
#include "core/planning/prepared_map.h"
#include "core/render/render.h"
#include "gtest/gtest.h"
#include "testing/svg_check.h"

namespace dpnav {
namespace {

TEST(RenderOrdersTest, DrawsWaypointsDeviationsArcsAndTheClearancePoint) {
  RectWorld w;
  w.name = "orders";
  w.width = 100;
  w.height = 50;
  w.obstacles.push_back({Vec2(40, 0), Vec2(60, 30)});
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  const Polyline path = {Vec2(10, 10), Vec2(40, 30), Vec2(60, 30), Vec2(90, 10)};
  ArcOptions ao;
  ao.turning_radius = 5;
  ao.start_heading = std::numbers::pi / 2;
  auto arcs = FitArcs(w, (*prepared)->checker(), path, ao);
  ASSERT_TRUE(arcs.ok()) << arcs.status();
  int real_arcs = 0;
  for (const PathArc& a : arcs->arcs) real_arcs += a.radius > 0 ? 1 : 0;
  ASSERT_GE(real_arcs, 2);

  RenderInput in = RenderInputFor(**prepared);
  in.paths.push_back({"dp_plus", path, "", false});
  in.start = path.front();
  in.goal = path.back();
  RenderOrderLayer order;
  order.waypoints.push_back({Vec2(30, 40), 0, 0});  // Through the point.
  order.waypoints.push_back({Vec2(50, 40), 4, 4});  // A disc.
  order.waypoints.push_back({Vec2(70, 40), 6, 3});  // An ellipse.
  order.arcs = arcs->arcs;
  order.arcs_start = path.front();
  order.arcs_goal = path.back();
  order.min_clearance_at = Vec2(40, 30);
  order.min_clearance = 0;
  in.order = order;
  RenderOptions ro;
  ro.size_px = 800;
  auto svg = RenderSvg(in, ro);
  ASSERT_TRUE(svg.ok()) << svg.status();
  const testing::ParsedSvg doc = testing::ParseSvgText(*svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  const double scale = 800.0 / 100;

  EXPECT_EQ(doc.Count("waypoint"), 3u);
  ASSERT_EQ(doc.Count("deviation"), 2u);
  const auto& dev = doc.by_class.at("deviation");
  EXPECT_DOUBLE_EQ(std::stod(dev[0].at("rx")), 4 * scale);
  EXPECT_DOUBLE_EQ(std::stod(dev[1].at("rx")), 6 * scale);
  EXPECT_DOUBLE_EQ(std::stod(dev[1].at("ry")), 3 * scale);

  ASSERT_EQ(doc.Count("arc"), static_cast<size_t>(real_arcs));
  EXPECT_EQ(doc.Count("driven"), 1u);
  size_t k = 0;
  for (const auto& el : doc.by_class.at("arc")) {
    while (arcs->arcs[k].radius == 0) ++k;
    const PathArc& a = arcs->arcs[k++];
    EXPECT_NEAR(std::stod(el.at("data-radius")), a.radius, 0.006);
    double x0, y0, rx, ry, rot, x1, y1;
    int large, sweep;
    ASSERT_EQ(std::sscanf(el.at("d").c_str(), "M%lf,%lf A%lf,%lf %lf %d,%d %lf,%lf", &x0, &y0, &rx,
                          &ry, &rot, &large, &sweep, &x1, &y1),
              9)
        << el.at("d");
    EXPECT_NEAR(rx, a.radius * scale, 0.006);
    EXPECT_NEAR(ry, a.radius * scale, 0.006);
    EXPECT_EQ(large, std::abs(a.sweep) > std::numbers::pi ? 1 : 0);
    // y up on screen flips the turn: a counter-clockwise world arc is drawn
    // with SVG's negative-angle (sweep 0) flag.
    EXPECT_EQ(sweep, a.sweep > 0 ? 0 : 1);
    const double chord = 2 * a.radius * std::sin(std::abs(a.sweep) / 2) * scale;
    EXPECT_NEAR(std::hypot(x1 - x0, y1 - y0), chord, 0.02);
  }
  ASSERT_EQ(doc.Count("min-clearance"), 1u);
  EXPECT_EQ(std::stod(doc.by_class.at("min-clearance")[0].at("data-clearance")), 0);
}

// A narrow stretch (a passage narrower than a wanted clearance) is one
// polyline.narrow under the paths, at the documented scale with y up, and a
// legend line counts them; a non-finite point is refused.
TEST(RenderOrdersTest, NarrowStretchesAreBandsUnderThePaths) {
  RectWorld w;
  w.width = 100;
  w.height = 50;
  const Map map = w;
  RenderInput in;
  in.map = &map;
  in.paths.push_back({"dp_plus", {Vec2(10, 10), Vec2(50, 25), Vec2(90, 10)}, "", false});
  in.narrow.push_back({"dp_plus", {Vec2(10, 10), Vec2(50, 25)}});
  RenderOptions ro;
  ro.size_px = 800;
  auto svg = RenderSvg(in, ro);
  ASSERT_TRUE(svg.ok()) << svg.status();
  const testing::ParsedSvg doc = testing::ParseSvgText(*svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  ASSERT_EQ(doc.Count("narrow"), 1u);
  const auto& band = doc.by_class.at("narrow")[0];
  EXPECT_EQ(band.at("data-label"), "dp_plus");
  double x0, y0, x1, y1;
  ASSERT_EQ(std::sscanf(band.at("points").c_str(), "%lf,%lf %lf,%lf", &x0, &y0, &x1, &y1), 4);
  const double scale = 800.0 / 100;
  EXPECT_NEAR(x1 - x0, 40 * scale, 0.011);
  EXPECT_NEAR(y1 - y0, -15 * scale, 0.011);  // y up: higher in the world is higher up.
  EXPECT_LT(svg->find("class=\"narrow\""), svg->find("class=\"path\""));
  EXPECT_NE(doc.text.find("narrower than the clearance asked: 1 passages"), std::string::npos);
  in.narrow[0].points[1] = Vec2(std::nan(""), 1);
  EXPECT_EQ(RenderSvg(in, ro).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RenderOrdersTest, MalformedOrderIsInvalidArgument) {
  RectWorld w;
  w.width = 10;
  w.height = 10;
  const Map map = w;
  RenderInput in;
  in.map = &map;
  RenderOrderLayer order;
  order.waypoints.push_back({Vec2(1, 1), -1, -1});
  in.order = order;
  EXPECT_EQ(RenderSvg(in, {}).status().code(), absl::StatusCode::kInvalidArgument);
  in.order->waypoints.clear();
  in.order->arcs.push_back({Vec2(1, 1), std::nan(""), 0, 1, 0, 0});
  EXPECT_EQ(RenderSvg(in, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace dpnav
