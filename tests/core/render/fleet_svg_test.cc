// RenderFleetSvg: the picture parses as SVG, has one route, start, goal and
// animated disc per robot, and each disc's animateMotion has the path's
// points (in the picture's pixels) and its times over the animation's length,
// recomputed here from the inputs.
#include "core/render/fleet_svg.h"

#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "tests/testing/svg_check.h"

namespace dpnav {
namespace {

using testing::ParsedSvg;
using testing::ParseSvgText;

OccupancyGrid TenByFive() {
  OccupancyGrid g;
  g.name = "ten";
  g.width = 10;
  g.height = 5;
  g.blocked.assign(50, 0);
  g.blocked[2 * 10 + 4] = 1;
  return g;
}

std::vector<double> Numbers(const std::string& text, char sep) {
  std::vector<double> out;
  for (absl::string_view part : absl::StrSplit(text, sep)) {
    double v = 0;
    EXPECT_TRUE(absl::SimpleAtod(part, &v)) << part;
    out.push_back(v);
  }
  return out;
}

TEST(FleetSvg, OneAnimatedDiscPerRobotWithThePathsTimes) {
  const OccupancyGrid g = TenByFive();
  const std::vector<FleetSvgRobot> robots = {
      {"a",
       {Vec2(0.5, 0.5), Vec2(3.5, 0.5), Vec2(3.5, 0.5), Vec2(9.5, 4.5)},
       {0, 3, 4, 11.2},
       0.35},
      {"b", {Vec2(9.5, 0.5), Vec2(0.5, 0.5)}, {0, 9}, 0.35},
  };
  FleetSvgOptions options;
  options.size_px = 500;  // 50 px per cell.
  options.pause_s = 1;
  options.y_axis = YAxis::kDown;
  auto svg = RenderFleetSvg(g, robots, options);
  ASSERT_TRUE(svg.ok()) << svg.status();
  const ParsedSvg parsed = ParseSvgText(*svg);
  ASSERT_TRUE(parsed.ok) << parsed.error;
  EXPECT_EQ(parsed.root, "svg");
  EXPECT_EQ(parsed.Count("grid-blocked"), 1u);
  EXPECT_EQ(parsed.Count("fleet-route"), 2u);
  EXPECT_EQ(parsed.Count("fleet-start"), 2u);
  EXPECT_EQ(parsed.Count("fleet-goal"), 2u);
  ASSERT_EQ(parsed.Count("fleet-robot"), 2u);
  ASSERT_EQ(parsed.Count("fleet-motion"), 2u);

  const double duration = 11.2 + 1;  // The latest arrival plus the pause.
  for (size_t k = 0; k < robots.size(); ++k) {
    const auto& motion = parsed.by_class.at("fleet-motion")[k];
    EXPECT_EQ(motion.at("dur"), "12.2s");
    EXPECT_EQ(parsed.by_class.at("fleet-robot")[k].at("data-label"), robots[k].label);
    const std::vector<double> times = Numbers(motion.at("keyTimes"), ';');
    // The path's points, then the stay at the goal until the end.
    ASSERT_EQ(times.size(), robots[k].times.size() + 1);
    for (size_t i = 0; i < robots[k].times.size(); ++i) {
      EXPECT_NEAR(times[i], robots[k].times[i] / duration, 1e-6);
    }
    EXPECT_EQ(times.front(), 0);
    EXPECT_EQ(times.back(), 1);
    const std::vector<std::string> values = absl::StrSplit(motion.at("values"), ';');
    ASSERT_EQ(values.size(), times.size());
    for (size_t i = 0; i < values.size(); ++i) {
      const Vec2& p = robots[k].points[std::min(i, robots[k].points.size() - 1)];
      const std::vector<double> xy = Numbers(values[i], ',');
      ASSERT_EQ(xy.size(), 2u);
      // 10 px of padding, 24 of title; y down, 50 px a cell.
      EXPECT_NEAR(xy[0], 10 + 50 * p.x(), 1e-3);
      EXPECT_NEAR(xy[1], 24 + 50 * p.y(), 1e-3);
    }
  }
}

TEST(FleetSvg, BadRobotsAreRefused) {
  const OccupancyGrid g = TenByFive();
  FleetSvgRobot backwards{"x", {Vec2(0.5, 0.5), Vec2(1.5, 0.5)}, {2, 1}, 0.3};
  EXPECT_FALSE(RenderFleetSvg(g, {backwards}, {}).ok());
  FleetSvgRobot uneven{"x", {Vec2(0.5, 0.5)}, {0, 1}, 0.3};
  EXPECT_FALSE(RenderFleetSvg(g, {uneven}, {}).ok());
  FleetSvgRobot empty{"x", {}, {}, 0.3};
  EXPECT_FALSE(RenderFleetSvg(g, {empty}, {}).ok());
  FleetSvgOptions bad;
  bad.size_px = 3;
  EXPECT_FALSE(RenderFleetSvg(g, {}, bad).ok());
}

TEST(FleetSvg, LabelsAreEscaped) {
  const OccupancyGrid g = TenByFive();
  const FleetSvgRobot r{"<&\"robot\">", {Vec2(0.5, 0.5)}, {0}, 0.3};
  auto svg = RenderFleetSvg(g, {r}, {});
  ASSERT_TRUE(svg.ok()) << svg.status();
  const ParsedSvg parsed = ParseSvgText(*svg);
  ASSERT_TRUE(parsed.ok) << parsed.error;
  EXPECT_EQ(parsed.by_class.at("fleet-robot")[0].at("data-label"), r.label);
}

}  // namespace
}  // namespace dpnav
