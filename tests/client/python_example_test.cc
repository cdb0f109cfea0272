// Runs the Python examples (client/python/fleet_manager.py and
// order_client.py, on stubs generated at build time) against a real
// in-process server.
#include <unistd.h>

#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/client/client_test_util.h"
#include "tests/testing/brute_force.h"
#include "tests/testing/order_check.h"
#include "tests/testing/svg_check.h"

namespace dpnav {
namespace {

using dpnav::testing::BinaryPath;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;

// The Python interpreter the build found, or "" when the stubs are missing.
std::string PythonWithStubs() {
  const std::string python(
      absl::StripAsciiWhitespace(ReadWholeFile(BinaryPath("client/python/python3_path.txt"))));
  const std::string gen = BinaryPath("client/python/gen");
  if (python.empty() || ::access((gen + "/dpnav/v1/dpnav_pb2_grpc.py").c_str(), R_OK) != 0) {
    return "";
  }
  return python;
}

constexpr char kNoStubs[] =
    "no Python stubs (needs python3-grpcio and grpc_python_plugin; build the "
    "dpnav_python_stubs target)";

TEST(PythonExampleTest, FleetManagerRegistersAndPlansForEveryRobot) {
  const std::string python = PythonWithStubs();
  const std::string gen = BinaryPath("client/python/gen");
  if (python.empty()) GTEST_SKIP() << kNoStubs;
  auto started = dpnav::testing::StartLoopbackServer();
  ASSERT_NE(started, nullptr);
  server::Server& server = *started;

  auto r = RunCommand({"/usr/bin/env", "PYTHONPATH=" + gen, python,
                       SourcePath("client/python/fleet_manager.py"), "--target", server.address(),
                       "--map", SourcePath("examples/maps/warehouse.json"), "--tasks",
                       SourcePath("examples/maps/warehouse.scen"), "--robots", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::vector<std::string> lines = absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 6u) << r.out;
  // The map it registered is the server's one map.
  auto client = Client::Create(dpnav::testing::TargetOptions(server.address()));
  ASSERT_TRUE(client.ok());
  auto maps = (*client)->ListMaps();
  ASSERT_TRUE(maps.ok());
  ASSERT_EQ(maps->maps_size(), 1);
  EXPECT_EQ(lines[0].rfind("map " + maps->maps(0).map_id() + " (warehouse, rect_world", 0), 0u)
      << lines[0];
  for (int robot = 0; robot < 5; ++robot) {
    const std::string& line = lines[static_cast<size_t>(robot) + 1];
    EXPECT_EQ(line.rfind(absl::StrCat("robot ", robot, ": OK length "), 0), 0u) << line;
    EXPECT_NE(line.find(", valid"), std::string::npos) << line;
  }

  // A server error comes back as one line and exit 1.
  r = RunCommand({"/usr/bin/env", "PYTHONPATH=" + gen, python,
                  SourcePath("client/python/fleet_manager.py"), "--target", server.address(),
                  "--map", SourcePath("examples/maps/README.md"), "--tasks",
                  SourcePath("examples/maps/warehouse.scen")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("fleet_manager: error"), std::string::npos) << r.err;
}

// A door of the warehouse's long wall closes: the example watches the map,
// blocks the door in an update, and replans exactly the robots whose paths
// went through it (found here by brute force on the edited world).
TEST(PythonExampleTest, FleetManagerReplansTheRobotsAnUpdateBreaks) {
  const std::string python = PythonWithStubs();
  const std::string gen = BinaryPath("client/python/gen");
  if (python.empty()) GTEST_SKIP() << kNoStubs;
  auto started = dpnav::testing::StartLoopbackServer();
  ASSERT_NE(started, nullptr);
  server::Server& server = *started;
  const Box door{{13900, 6600}, {14300, 7600}};
  constexpr int kRobots = 7;
  auto r = RunCommand({"/usr/bin/env", "PYTHONPATH=" + gen, python,
                       SourcePath("client/python/fleet_manager.py"), "--target", server.address(),
                       "--map", SourcePath("examples/maps/warehouse.json"), "--tasks",
                       SourcePath("examples/maps/warehouse.scen"), "--robots",
                       absl::StrCat(kRobots), "--close", "13900,6600,14300,7600"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  // The same plans on the base map, and the edited world built here.
  auto world = ReadMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(world.ok()) << world.status();
  Map edited = *world;
  std::get<RectWorld>(edited).obstacles.push_back(door);
  auto queries = ParseScenario(ReadWholeFile(SourcePath("examples/maps/warehouse.scen")));
  ASSERT_TRUE(queries.ok()) << queries.status();
  ASSERT_GE(queries->size(), static_cast<size_t>(kRobots));
  auto client = Client::Create(dpnav::testing::TargetOptions(server.address()));
  ASSERT_TRUE(client.ok());
  auto maps = (*client)->ListMaps();
  ASSERT_TRUE(maps.ok());
  ASSERT_EQ(maps->maps_size(), 2) << "the base and its version";
  std::string base_id, version_id;
  for (const auto& m : maps->maps()) (m.version() > 0 ? version_id : base_id) = m.map_id();
  ASSERT_FALSE(base_id.empty());
  ASSERT_FALSE(version_id.empty());

  std::set<int> expected_broken;
  for (int robot = 0; robot < kRobots; ++robot) {
    v1::PlanPathRequest request;
    request.set_map_id(base_id);
    const auto& q = (*queries)[static_cast<size_t>(robot)];
    request.mutable_start()->set_x(q.start.x());
    request.mutable_start()->set_y(q.start.y());
    request.mutable_goal()->set_x(q.goal.x());
    request.mutable_goal()->set_y(q.goal.y());
    auto plan = (*client)->PlanPath(request);
    ASSERT_TRUE(plan.ok()) << plan.status();
    Polyline path;
    for (const auto& p : plan->path()) path.push_back({p.x(), p.y()});
    if (!dpnav::testing::IsValidPath(edited, path).ok()) expected_broken.insert(robot);
    // Every robot still has a valid path on the version.
    request.set_map_id(version_id);
    plan = (*client)->PlanPath(request);
    ASSERT_TRUE(plan.ok()) << plan.status();
    path.clear();
    for (const auto& p : plan->path()) path.push_back({p.x(), p.y()});
    EXPECT_TRUE(dpnav::testing::IsValidPath(edited, path).ok()) << "robot " << robot;
  }
  ASSERT_FALSE(expected_broken.empty()) << "the door is on no robot's path: a weak test";

  std::vector<std::string> lines = absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_GE(lines.size(), static_cast<size_t>(kRobots) + 4) << r.out;
  EXPECT_EQ(lines[kRobots + 1].rfind("update " + version_id + " (version 1 of " + base_id, 0), 0u)
      << lines[kRobots + 1];
  EXPECT_EQ(lines[kRobots + 2], "event NEW_VERSION " + version_id + " version 1");
  std::vector<std::string> broken;
  for (int robot : expected_broken) broken.push_back(absl::StrCat(robot));
  EXPECT_EQ(lines[kRobots + 3], "broken robots: " + absl::StrJoin(broken, " "));
  ASSERT_EQ(lines.size(), static_cast<size_t>(kRobots) + 4 + expected_broken.size()) << r.out;
  size_t i = static_cast<size_t>(kRobots) + 4;
  for (int robot : expected_broken) {
    EXPECT_EQ(
        lines[i].rfind(absl::StrCat("robot ", robot, ": replanned on ", version_id, ": OK"), 0), 0u)
        << lines[i];
    EXPECT_NE(lines[i].find(", valid"), std::string::npos) << lines[i];
    ++i;
  }
}

// One order through client/python/order_client.py: the printed path is
// checked here, not by the server: it visits each waypoint's deviation region
// in order (point-to-polyline distance), enters no obstacle (brute force), keeps
// the asked clearance (exact segment-box distances), and its ETA is length /
// speed (no acceleration limit). The picture it asked for parses and shows the
// waypoints and their deviation shapes.
TEST(PythonExampleTest, OrderClientPlansAnOrderAndDrawsIt) {
  const std::string python = PythonWithStubs();
  const std::string gen = BinaryPath("client/python/gen");
  if (python.empty()) GTEST_SKIP() << kNoStubs;
  auto started = dpnav::testing::StartLoopbackServer();
  ASSERT_NE(started, nullptr);
  dpnav::testing::TempDir dir;
  const std::string svg_file = dir.File("order.svg");
  const std::vector<dpnav::testing::OrderRegion> regions = {
      {7000, 6000, 600, 600}, {16000, 3000, 800, 400}, {10000, 10000, 0, 0}};
  constexpr double kClearance = 200, kSpeed = 1000;
  auto r = RunCommand({"/usr/bin/env",
                       "PYTHONPATH=" + gen,
                       python,
                       SourcePath("client/python/order_client.py"),
                       "--target",
                       started->address(),
                       "--map",
                       SourcePath("examples/maps/warehouse.json"),
                       "--from",
                       "500,500",
                       "--to",
                       "19500,11500",
                       "--via",
                       "7000,6000,600",
                       "--via",
                       "16000,3000,800,400",
                       "--via",
                       "10000,10000",
                       "--start-heading",
                       "90",
                       "--goal-heading",
                       "0",
                       "--turning-radius",
                       "300",
                       "--min-clearance",
                       "200",
                       "--speed",
                       "1000",
                       "--render",
                       svg_file});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto out = nlohmann::json::parse(r.out);
  EXPECT_EQ(out["status"], "OK");
  EXPECT_EQ(out["reached"], 3);
  EXPECT_EQ(out["valid"], true) << "the server's ValidatePath";
  std::vector<Vec2> path;
  for (const auto& p : out["path"]) path.push_back(Vec2(p[0].get<double>(), p[1].get<double>()));
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), Vec2(500, 500));
  EXPECT_EQ(path.back(), Vec2(19500, 11500));
  EXPECT_TRUE(dpnav::testing::VisitsInOrder(path, regions, 1e-6));

  auto world = ReadMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_TRUE(dpnav::testing::IsValidPath(*world, path).ok());
  const RectWorld& rect = std::get<RectWorld>(*world);
  const double clearance = dpnav::testing::FreePathClearance(rect, path);
  EXPECT_GE(clearance, kClearance - 1e-6);
  EXPECT_NEAR(out["min_clearance"].get<double>(), clearance, 1e-6);
  const Vec2 where(out["min_clearance_at"][0].get<double>(),
                   out["min_clearance_at"][1].get<double>());
  EXPECT_NEAR(dpnav::testing::PointClearance(rect, where), clearance, 1e-6);
  double length = 0;
  for (size_t k = 0; k + 1 < path.size(); ++k) length += (path[k + 1] - path[k]).norm();
  EXPECT_NEAR(out["length"].get<double>(), length, 1e-6 * length);
  EXPECT_NEAR(out["eta_s"].get<double>(), length / kSpeed, 1e-6 * length / kSpeed);
  EXPECT_GE(out["arcs"].get<int>(), 1);

  const std::string text = ReadWholeFile(svg_file);
  EXPECT_EQ(out["picture"]["bytes"].get<size_t>(), text.size());
  const dpnav::testing::ParsedSvg svg = dpnav::testing::ParseSvgText(text);
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("waypoint"), regions.size());
  EXPECT_EQ(svg.Count("deviation"), 2u) << "a disc and an ellipse; none for the point";
  EXPECT_GE(svg.Count("arc"), 1u);
  EXPECT_EQ(svg.Count("min-clearance"), 1u);
  // RenderPath planned its dp_plus path for the same clearance (its note).
  EXPECT_NE(svg.text.find("dp_plus: clearance 200"), std::string::npos) << svg.text;

  // Bad arguments: exit 2 naming the flag, before any call.
  r = RunCommand({"/usr/bin/env", "PYTHONPATH=" + gen, python,
                  SourcePath("client/python/order_client.py"), "--target", started->address(),
                  "--map", SourcePath("examples/maps/warehouse.json"), "--from", "500,500", "--to",
                  "19500,11500", "--via", "1,x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--via"), std::string::npos) << r.err;
}

// A waypoint inside a shelf (checked here on the map's boxes) cannot be
// reached: the order answers NO_PATH with the waypoints reached before it,
// and the example exits 1.
TEST(PythonExampleTest, OrderClientReportsAnUnreachableWaypoint) {
  const std::string python = PythonWithStubs();
  const std::string gen = BinaryPath("client/python/gen");
  if (python.empty()) GTEST_SKIP() << kNoStubs;
  auto world = ReadMapFile(SourcePath("examples/maps/warehouse.json"));
  ASSERT_TRUE(world.ok()) << world.status();
  const Vec2 inside(3000, 1600);
  bool in_a_box = false;
  for (const Box& b : std::get<RectWorld>(*world).obstacles) in_a_box |= b.ContainsOpen(inside);
  ASSERT_TRUE(in_a_box);
  auto started = dpnav::testing::StartLoopbackServer();
  ASSERT_NE(started, nullptr);
  auto r = RunCommand({"/usr/bin/env", "PYTHONPATH=" + gen, python,
                       SourcePath("client/python/order_client.py"), "--target", started->address(),
                       "--map", SourcePath("examples/maps/warehouse.json"), "--from", "500,500",
                       "--to", "19500,11500", "--via", "7000,6000,600", "--via", "3000,1600",
                       "--speed", "1000"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  const auto out = nlohmann::json::parse(r.out);
  EXPECT_EQ(out["status"], "NO_PATH");
  EXPECT_EQ(out["reached"], 1);
}

}  // namespace
}  // namespace dpnav
