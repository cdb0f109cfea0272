// The remote `plan` command's driving flags as a user runs them (the real
// binary against an in-process server): --turning-radius with
// --start-heading gives the arcs (each of the asked radius, the first
// starting at the start), the driven length and the kept corners in --json
// and as "arc" lines in text; --min-clearance gives the path and its
// fallbacks; --clearance-weight the dial's clearance target, kept (by this
// file's own distance to the warehouse's boxes) outside the listed
// fallbacks; malformed values are one error line and a non-zero exit.
#include <cmath>
#include <string>

#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/io/map_io.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/cli/cli_loopback_fixture.h"
#include "tests/client/client_test_util.h"
#include "tests/testing/order_check.h"

namespace dpnav {
namespace {

using dpnav::testing::CliBinary;
using dpnav::testing::CommandResult;
using dpnav::testing::CountLines;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;

class CliDriveFlagsTest : public dpnav::testing::CliLoopbackTest {};

TEST_F(CliDriveFlagsTest, TurningRadiusGivesArcs) {
  auto r = Dpnav({"plan", "--map", id_, "--from", "500,500", "--to", "19500,11500",
                  "--turning-radius", "200", "--start-heading", "90", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto line = nlohmann::json::parse(r.out);
  ASSERT_TRUE(line.contains("arcs")) << r.out;
  ASSERT_GE(line["arcs"].size(), 1u);
  const auto& first = line["arcs"][0];
  if (line["start_heading_honoured"].get<bool>()) {
    // The start arc begins at the start: centre + r (cos a, sin a).
    const double r0 = first[2], a0 = first[3];
    EXPECT_NEAR(first[0].get<double>() + r0 * std::cos(a0), 500, 1e-6);
    EXPECT_NEAR(first[1].get<double>() + r0 * std::sin(a0), 500, 1e-6);
  }
  for (const auto& a : line["arcs"]) {
    const double radius = a[2];
    EXPECT_TRUE(radius == 200 || radius == 0) << radius;
  }
  EXPECT_GE(line["driven_length"].get<double>(), line["length"].get<double>() - 1e-6);
  EXPECT_TRUE(line["kept_corners"].is_array());
  // Text: a "# driven length" line and one "arc" line per arc.
  r = Dpnav({"plan", "--map", id_, "--from", "500,500", "--to", "19500,11500", "--turning-radius",
             "200"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("# driven length"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\narc "), std::string::npos) << r.out;
}

TEST_F(CliDriveFlagsTest, MinClearanceIsSentAndAnswered) {
  auto r = Dpnav({"plan", "--map", id_, "--from", "500,500", "--to", "19500,11500",
                  "--min-clearance", "300", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto line = nlohmann::json::parse(r.out);
  EXPECT_EQ(line["status"], "OK");
  // Either the path keeps 300 all along or its narrower stretches are listed.
  EXPECT_TRUE(line["min_clearance"].get<double>() >= 300 - 1e-6 ||
              line.contains("clearance_fallbacks"))
      << r.out;
}

TEST_F(CliDriveFlagsTest, ClearanceWeightIsSentAndItsTargetKept) {
  auto r = Dpnav({"plan", "--map", id_, "--from", "500,500", "--to", "19500,11500",
                  "--clearance-weight", "0.5", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto line = nlohmann::json::parse(r.out);
  EXPECT_EQ(line["status"], "OK");
  ASSERT_TRUE(line.contains("clearance_target")) << r.out;
  const double target = line["clearance_target"].get<double>();
  EXPECT_GT(target, 0);
  std::vector<Vec2> path;
  for (const auto& p : line["path"]) path.push_back(Vec2(p[0].get<double>(), p[1].get<double>()));
  ASSERT_GE(path.size(), 2u);
  std::vector<bool> in(path.size(), false);
  if (line.contains("clearance_fallbacks")) {
    for (const auto& f : line["clearance_fallbacks"]) {
      for (int k = f[0].get<int>(); k < f[1].get<int>(); ++k) in.at(k) = true;
    }
  }
  auto world = ReadMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(world.ok()) << world.status();
  const RectWorld& rect = std::get<RectWorld>(*world);
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (in[k]) continue;
    EXPECT_GE(dpnav::testing::FreePathClearance(rect, {path[k], path[k + 1]}), target - 1e-6) << k;
  }
  // Text output: the summary line names the target.
  r = Dpnav({"plan", "--map", id_, "--from", "500,500", "--to", "19500,11500", "--clearance-weight",
             "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("clearance target "), std::string::npos) << r.out;
}

TEST_F(CliDriveFlagsTest, BadClearanceWeightIsOneErrorLine) {
  for (const std::vector<std::string>& flags : std::vector<std::vector<std::string>>{
           {"--clearance-weight", "1.5"},
           {"--clearance-weight", "nan"},
           {"--clearance-weight", "0.5", "--min-clearance", "3"}}) {
    std::vector<std::string> args = {"plan",    "--map", id_,          "--from",
                                     "500,500", "--to",  "19500,11500"};
    args.insert(args.end(), flags.begin(), flags.end());
    auto r = Dpnav(args);
    EXPECT_EQ(r.exit_code, 2) << flags[1];
    EXPECT_EQ(CountLines(r.err), 1) << flags[1] << ": " << r.err;
    EXPECT_NE(r.err.find("--clearance-weight"), std::string::npos) << r.err;
  }
}

TEST_F(CliDriveFlagsTest, BadValuesAreOneErrorLine) {
  for (const char* flag : {"--turning-radius", "--min-clearance", "--start-heading"}) {
    auto r = Dpnav({"plan", "--map", id_, "--from", "500,500", "--to", "19500,11500", flag,
                    std::string(flag) == "--start-heading" ? "nan" : "-1"});
    EXPECT_NE(r.exit_code, 0) << flag;
    EXPECT_EQ(CountLines(r.err), 1) << flag << ": " << r.err;
  }
}

}  // namespace
}  // namespace dpnav
