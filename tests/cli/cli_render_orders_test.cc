// `dpnav --server ADDR render` with an order's flags (--via, --turning-radius,
// --start-heading, --goal-heading, --show-clearance) as a user runs it (the
// real binary against an in-process server on loopback). The SVG it writes is
// parsed and measured: the picture's frame is recovered from the start and
// goal marks, then every waypoint mark, deviation disc or ellipse, arc and the
// least-clearance mark must sit where the order put it, the drawn tour must
// visit each deviation region in order (point-to-polyline distance computed
// here) and the clearance mark must agree with a brute-force distance to the
// map's boxes. With --min-clearance / --clearance-weight the drawn dp_plus
// path's least clearance (computed here) is the one its JSON entry reports,
// the clearance asked for is kept where no passage is drawn. Malformed values
// are one error line and exit 2; the server's waypoint limit is one line and
// exit 1.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/io/map_io.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/cli/cli_loopback_fixture.h"
#include "tests/client/client_test_util.h"
#include "tests/testing/order_check.h"
#include "tests/testing/svg_check.h"

namespace dpnav {
namespace {

using dpnav::testing::CliBinary;
using dpnav::testing::CommandResult;
using dpnav::testing::CountLines;
using dpnav::testing::FirstVisit;
using dpnav::testing::ParsedSvg;
using dpnav::testing::ParseSvgText;
using dpnav::testing::PointClearance;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::ScaledSegmentDistance;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;
using Attrs = std::map<std::string, std::string>;
using Region = dpnav::testing::OrderRegion;

constexpr double kStartX = 500, kStartY = 500, kGoalX = 19500, kGoalY = 11500;
constexpr double kRadius = 300;
// The picture's numbers carry two decimals: 0.01 px is 0.2 world units at
// the scale of a 1000 px picture of the 20000-wide warehouse.
constexpr double kWorldTol = 1.0;

double Num(const std::string& text) {
  double v = 0;
  EXPECT_TRUE(absl::SimpleAtod(text, &v)) << "'" << text << "'";
  return v;
}

// World <-> picture, recovered from the start and goal marks alone.
struct Frame {
  double sx = 0, sy = 0, ox = 0, oy = 0;  // px = o + s * world.
  Vec2 ToWorld(double px, double py) const { return Vec2((px - ox) / sx, (py - oy) / sy); }
  double Px(double x) const { return ox + sx * x; }
  double Py(double y) const { return oy + sy * y; }
};

Frame FrameFrom(const ParsedSvg& svg) {
  Frame f;
  const Attrs& s = svg.by_class.at("start").at(0);
  const Attrs& g = svg.by_class.at("goal").at(0);
  f.sx = (Num(g.at("cx")) - Num(s.at("cx"))) / (kGoalX - kStartX);
  f.sy = (Num(g.at("cy")) - Num(s.at("cy"))) / (kGoalY - kStartY);
  f.ox = Num(s.at("cx")) - f.sx * kStartX;
  f.oy = Num(s.at("cy")) - f.sy * kStartY;
  return f;
}

// "x,y" pairs separated by spaces or SVG path letters, in world units.
std::vector<Vec2> WorldPoints(const Frame& f, const std::vector<double>& px) {
  std::vector<Vec2> out;
  for (size_t k = 0; k + 1 < px.size(); k += 2) out.push_back(f.ToWorld(px[k], px[k + 1]));
  return out;
}

std::vector<double> Numbers(const std::string& text) {
  std::vector<double> out;
  for (absl::string_view t : absl::StrSplit(text, absl::ByAnyChar(" ,MLA"), absl::SkipEmpty())) {
    out.push_back(Num(std::string(t)));
  }
  return out;
}

class CliRenderOrdersTest : public dpnav::testing::CliLoopbackTest {
 protected:
  std::vector<std::string> RenderArgs(const std::string& out) {
    return {"render",      "--map",     id_,       "--from", "500,500", "--to",
            "19500,11500", "--planner", "dp_plus", "--out",  out};
  }
};

// Checks the order's waypoint marks and deviation shapes in the picture.
void ExpectWaypointsDrawn(const ParsedSvg& svg, const Frame& f, const std::vector<Region>& want) {
  ASSERT_EQ(svg.Count("waypoint"), want.size());
  std::vector<Region> shapes;
  for (const Region& w : want) {
    if (w.rx > 0) shapes.push_back(w);
  }
  ASSERT_EQ(svg.Count("deviation"), shapes.size());
  for (size_t k = 0; k < want.size(); ++k) {
    const Attrs& mark = svg.by_class.at("waypoint")[k];
    EXPECT_NEAR(Num(mark.at("cx")), f.Px(want[k].x), 0.011) << k;
    EXPECT_NEAR(Num(mark.at("cy")), f.Py(want[k].y), 0.011) << k;
  }
  for (size_t k = 0; k < shapes.size(); ++k) {
    const Attrs& e = svg.by_class.at("deviation")[k];
    EXPECT_NEAR(Num(e.at("cx")), f.Px(shapes[k].x), 0.011) << k;
    EXPECT_NEAR(Num(e.at("cy")), f.Py(shapes[k].y), 0.011) << k;
    EXPECT_NEAR(Num(e.at("rx")), shapes[k].rx * f.sx, 0.011) << k;
    EXPECT_NEAR(Num(e.at("ry")), shapes[k].ry * std::abs(f.sy), 0.011) << k;
  }
}

// An arc of radius r that leaves (or reaches) `end` with heading h has its
// centre at end +- r (-sin h, cos h); `other` (its far end) is r from one.
bool TangentAt(const Vec2& end, double heading, const Vec2& other) {
  const Vec2 n(-std::sin(heading), std::cos(heading));
  return std::min(std::abs((other - (end + kRadius * n)).norm() - kRadius),
                  std::abs((other - (end - kRadius * n)).norm() - kRadius)) <= kWorldTol;
}

TEST_F(CliRenderOrdersTest, OrderLayerIsDrawnWhereAsked) {
  const std::string out = dir_.File("order.svg");
  const std::vector<Region> want = {
      {7000, 6000, 600, 600}, {16000, 3000, 800, 400}, {10000, 10000, 0, 0}};
  auto args = RenderArgs(out);
  args.insert(args.end(), {"--via", "7000,6000,600", "--via", "16000,3000,800,400", "--via",
                           "10000,10000", "--turning-radius", "300", "--start-heading", "90",
                           "--goal-heading", "0", "--show-clearance", "--size", "1000"});
  auto r = Dpnav(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ParsedSvg svg = ParseSvgText(ReadWholeFile(out));
  ASSERT_TRUE(svg.ok) << svg.error;
  const Frame f = FrameFrom(svg);
  ASSERT_GT(f.sx, 0);
  EXPECT_NEAR(f.sy, -f.sx, 1e-4) << "one scale on both axes, y up";
  ExpectWaypointsDrawn(svg, f, want);

  // The tour (drawn last) visits every region, in order.
  std::vector<Vec2> tour;
  for (const Attrs& p : svg.by_class.at("path")) {
    if (p.at("data-label") == "tour") tour = WorldPoints(f, Numbers(p.at("points")));
  }
  ASSERT_GE(tour.size(), 2u);
  EXPECT_LE((tour.front() - Vec2(kStartX, kStartY)).norm(), kWorldTol);
  EXPECT_LE((tour.back() - Vec2(kGoalX, kGoalY)).norm(), kWorldTol);
  int at = 0;
  for (size_t k = 0; k < want.size(); ++k) {
    at = FirstVisit(tour, want[k], at, kWorldTol);
    ASSERT_GE(at, 0) << "waypoint " << k << " not visited after the one before";
  }

  // Arcs of the asked radius; the first leaves the start heading 90 degrees,
  // the last reaches the goal heading 0.
  ASSERT_GE(svg.Count("arc"), 1u);
  std::vector<std::vector<Vec2>> arcs;
  for (const Attrs& a : svg.by_class.at("arc")) {
    EXPECT_NEAR(Num(a.at("data-radius")), kRadius, 1e-9);
    const std::vector<double> n = Numbers(a.at("d"));  // x0 y0 rx ry rot large sweep x1 y1
    ASSERT_EQ(n.size(), 9u) << a.at("d");
    EXPECT_NEAR(n[2], kRadius * f.sx, 0.011);
    EXPECT_NEAR(n[3], kRadius * f.sx, 0.011);
    arcs.push_back(WorldPoints(f, {n[0], n[1], n[7], n[8]}));
    EXPECT_LE((arcs.back()[1] - arcs.back()[0]).norm(), 2 * kRadius + kWorldTol);
  }
  EXPECT_LE((arcs.front()[0] - Vec2(kStartX, kStartY)).norm(), kWorldTol);
  EXPECT_TRUE(TangentAt(arcs.front()[0], std::numbers::pi / 2, arcs.front()[1]));
  EXPECT_LE((arcs.back()[1] - Vec2(kGoalX, kGoalY)).norm(), kWorldTol);
  EXPECT_TRUE(TangentAt(arcs.back()[1], 0, arcs.back()[0]));

  // The least-clearance mark: on the tour, its clearance the brute-force one.
  ASSERT_EQ(svg.Count("min-clearance"), 1u);
  const Attrs& c = svg.by_class.at("min-clearance")[0];
  const Vec2 where = f.ToWorld(Num(c.at("cx")), Num(c.at("cy")));
  auto world = ReadMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_NEAR(Num(c.at("data-clearance")), PointClearance(std::get<RectWorld>(*world), where),
              kWorldTol);
  double on_tour = 1e300;
  for (size_t k = 0; k + 1 < tour.size(); ++k) {
    on_tour = std::min(on_tour, ScaledSegmentDistance(where, tour[k], tour[k + 1]));
  }
  EXPECT_LE(on_tour, kWorldTol);
}

TEST_F(CliRenderOrdersTest, ClearanceFlagsPlanTheDrawnPath) {
  auto world = ReadMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(world.ok()) << world.status();
  const RectWorld& rect = std::get<RectWorld>(*world);
  for (const std::vector<std::string>& flags : std::vector<std::vector<std::string>>{
           {"--min-clearance", "200"}, {"--clearance-weight", "0.5"}}) {
    const std::string out = dir_.File("clearance.svg");
    auto args = RenderArgs(out);
    args.insert(args.end(), {flags[0], flags[1], "--size", "1000", "--no-skeleton"});
    auto r = Dpnav(args);
    ASSERT_EQ(r.exit_code, 0) << flags[0] << ": " << r.err;
    const auto info = nlohmann::json::parse(r.out);
    const nlohmann::json* entry = nullptr;
    for (const auto& p : info["paths"]) {
      if (p["label"] == "dp_plus") entry = &p;
    }
    ASSERT_NE(entry, nullptr) << r.out;
    ASSERT_EQ((*entry)["status"], "OK") << r.out;
    const double target = (*entry)["clearance_target"].get<double>();
    if (flags[0] == "--min-clearance") {
      EXPECT_EQ(target, 200);
    }
    EXPECT_GT(target, 0);
    const ParsedSvg svg = ParseSvgText(ReadWholeFile(out));
    ASSERT_TRUE(svg.ok) << svg.error;
    const Frame f = FrameFrom(svg);
    std::vector<Vec2> path;
    for (const Attrs& p : svg.by_class.at("path")) {
      if (p.at("data-label") == "dp_plus") path = WorldPoints(f, Numbers(p.at("points")));
    }
    ASSERT_GE(path.size(), 2u);
    const double least = dpnav::testing::FreePathClearance(rect, path);
    EXPECT_NEAR((*entry)["min_clearance"].get<double>(), least, kWorldTol) << flags[0];
    EXPECT_EQ((*entry)["clearance_fallbacks"].get<size_t>(), svg.Count("narrow")) << flags[0];
    if (svg.Count("narrow") == 0) {
      EXPECT_GE(least, target - kWorldTol) << flags[0];
    }
  }
}

TEST_F(CliRenderOrdersTest, WithoutOrderFlagsNoOrderLayer) {
  const std::string out = dir_.File("plain.svg");
  auto r = Dpnav(RenderArgs(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ParsedSvg svg = ParseSvgText(ReadWholeFile(out));
  ASSERT_TRUE(svg.ok) << svg.error;
  for (const char* cls : {"waypoint", "deviation", "arc", "min-clearance"}) {
    EXPECT_EQ(svg.Count(cls), 0u) << cls;
  }
}

TEST_F(CliRenderOrdersTest, BadValuesAreOneErrorLine) {
  const std::string out = dir_.File("bad.svg");
  const std::vector<std::vector<std::string>> bad = {
      {"--via", "1,2,3,4,5"},        {"--via", "1,x"},
      {"--via", "7000,6000,-3"},     {"--via", "1,2,inf"},
      {"--turning-radius", "-1"},    {"--turning-radius", "nan"},
      {"--start-heading", "nan"},    {"--goal-heading", "abc"},
      {"--clearance-weight", "1.5"}, {"--min-clearance", "-1"},
      {"--clearance-weight", "nan"},
  };
  for (const auto& flags : bad) {
    auto args = RenderArgs(out);
    args.insert(args.end(), flags.begin(), flags.end());
    auto r = Dpnav(args);
    EXPECT_EQ(r.exit_code, 2) << flags[0] << " " << flags[1];
    EXPECT_EQ(CountLines(r.err), 1) << flags[0] << " " << flags[1] << ": " << r.err;
    EXPECT_NE(r.err.find(flags[0]), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(ReadWholeFile(out).empty()) << "no picture for bad flags";
  }
}

TEST_F(CliRenderOrdersTest, TooManyWaypointsIsTheServersError) {
  const std::string out = dir_.File("many.svg");
  auto args = RenderArgs(out);
  for (int k = 0; k < 257; ++k) args.insert(args.end(), {"--via", "7000,6000"});
  auto r = Dpnav(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("dpnav --server render: error: INVALID_ARGUMENT: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("256"), std::string::npos) << r.err;
  EXPECT_TRUE(ReadWholeFile(out).empty());
}

}  // namespace
}  // namespace dpnav
