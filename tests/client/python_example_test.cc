// Runs the Python fleet-manager example (client/python/fleet_manager.py, on
// stubs generated at build time) against a real in-process server.
#include <unistd.h>

#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "server/server.h"
#include "tests/client/client_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::BinaryPath;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;

TEST(PythonExampleTest, FleetManagerRegistersAndPlansForEveryRobot) {
  const std::string python(
      absl::StripAsciiWhitespace(ReadWholeFile(BinaryPath("client/python/python3_path.txt"))));
  const std::string gen = BinaryPath("client/python/gen");
  if (python.empty() || ::access((gen + "/dpnav/v1/dpnav_pb2_grpc.py").c_str(), R_OK) != 0) {
    GTEST_SKIP() << "no Python stubs (needs python3-grpcio and grpc_python_plugin; build the "
                    "dpnav_python_stubs target)";
  }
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

}  // namespace
}  // namespace dpnav
