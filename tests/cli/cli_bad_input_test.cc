// Issue 6's bad-input table through the CLI (the real `dpnav` binary): the
// malformed inputs a user can type or hand over as files, sent to an
// in-process server on loopback (`dpnav --server ADDR register|plan|get|
// delete`) or planned offline (`dpnav plan-batch`). Each case asserts the exit
// code (2: bad flags, caught before any call; 1: the call or the input
// failed), exactly one line on stderr naming the error -- the server's status
// code for an RPC error -- and nothing on stdout; query-level failures
// (`plan --json`) assert instead the exit 1 and the one status line on
// stdout. The flag tables in cli_test.cc and cli_server_test.cc cover the
// usage errors; this table covers bad values and bad files.
#include <algorithm>
#include <filesystem>

#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/client/client_test_util.h"

namespace dpnav {
namespace {

using dpnav::testing::CliBinary;
using dpnav::testing::CommandResult;
using dpnav::testing::CountLines;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;
using dpnav::testing::WriteWholeFile;

const std::string kWarehouse = SourcePath("examples/maps/warehouse.json");
const std::string kTinyScen = SourcePath("tests/data/cli/tiny_world.scen");
const std::string kTinyWorld = SourcePath("tests/data/cli/tiny_world.json");
constexpr int kMaxMessageBytes = 1 << 20;

// A valid 4 x 3 PGM (254 = free) and a YAML naming `image`.
std::string Pgm() { return std::string("P5\n4 3\n255\n") + std::string(12, '\xfe'); }
std::string Yaml(const std::string& image, const std::string& resolution = "0.5") {
  return absl::StrCat("image: ", image, "\nresolution: ", resolution,
                      "\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                      "free_thresh: 0.196\n");
}

struct Case {
  std::string what;
  bool server;  // `dpnav --server ADDR ...`; else offline.
  std::vector<std::string> args;
  int exit_code;
  std::string fragment;      // In the one error line (or the status line).
  bool status_line = false;  // A query-level failure: one JSON line on stdout.
};

class CliBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    options.max_message_bytes = kMaxMessageBytes;
    options.max_map_cells = 1 << 20;
    server_ = dpnav::testing::StartLoopbackServer(options);
    ASSERT_NE(server_, nullptr);
  }

  CommandResult Dpnav(bool server, std::vector<std::string> args) {
    if (server) args.insert(args.begin(), {"--server", server_->address()});
    args.insert(args.begin(), CliBinary());
    return RunCommand(args);
  }

  std::string File(const std::string& name, const std::string& bytes) {
    const std::string path = dir_.File(name);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    WriteWholeFile(path, bytes);
    return path;
  }

  TempDir dir_;
  std::unique_ptr<server::Server> server_;
};

TEST_F(CliBadInputTest, EachMalformedInputExitsNonZeroWithOneLine) {
  // Registered (so plan has a map), and one map deleted (for the second delete).
  auto r = Dpnav(true, {"register", kWarehouse});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string id(absl::StripTrailingAsciiWhitespace(r.out));
  r = Dpnav(true, {"register", kTinyWorld});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string deleted(absl::StripTrailingAsciiWhitespace(r.out));
  r = Dpnav(true, {"delete", deleted});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string unknown = "m_00112233445566778899aabbccddeeff";

  // Map files, ROS ones in maps/ with a good image beside them and one
  // outside (so an escape fails for escaping, not for a missing file).
  const std::string outside = File("outside.pgm", Pgm());
  File("maps/good.pgm", Pgm());
  const std::string trunc_pgm = File("maps/trunc.pgm", "P5\n4 3\n255\n\xfe\xfe");
  (void)trunc_pgm;
  std::string big = R"({"name": "big", "width": 100000, "height": 100000, "obstacles": [)";
  for (int k = 0; k < 30000; ++k) {
    absl::StrAppend(&big, k ? "," : "", R"({"min_x": )", k, R"(, "min_y": 1, "max_x": )", k,
                    R"(.5, "max_y": 2})");
  }
  big += "]}";
  const std::map<std::string, std::string> files = {
      {"nan.json", R"({"width": "NaN", "height": 100, "obstacles": []})"},
      {"negative.json", R"({"width": -100, "height": 100, "obstacles": []})"},
      {"zero.json", R"({"width": 0, "height": 0, "obstacles": []})"},
      {"infinite.json", R"({"width": 1e999, "height": 100, "obstacles": []})"},
      {"inverted.json",
       R"({"width": 100, "height": 100, "obstacles": [{"min_x": 50, "min_y": 1, "max_x": 40, "max_y": 2}]})"},
      {"truncated.json", R"({"width": 100, "height": 100, "obstacles": [{"min_x": )"},
      {"empty.json", ""},
      {"big.json", big},
      {"huge.map", "type octile\nheight 1000000000\nwidth 1000000000\nmap\n"},
      {"zero.map", "type octile\nheight 1\nwidth 0\nmap\n\n"},
      {"negative.map", "type octile\nheight -3\nwidth 3\nmap\n...\n"},
      {"maps/trunc.yaml", Yaml("trunc.pgm")},
      {"maps/zero_res.yaml", Yaml("good.pgm", "0")},
      {"maps/neg_res.yaml", Yaml("good.pgm", "-0.5")},
      {"maps/escape.yaml", Yaml("../outside.pgm")},
      {"maps/absolute.yaml", Yaml(outside)},
      {"maps/missing.yaml", Yaml("absent.pgm")},
      {"maps/noimage.yaml", "resolution: 0.5\norigin: [0.0, 0.0, 0.0]\n"},
      {"inf.scen", "version 1\n0 m 100 100 inf 5 90 90 0\n"},
  };
  std::map<std::string, std::string> f;
  for (const auto& [name, bytes] : files) f[name] = File(name, bytes);
  ASSERT_GT(big.size(), static_cast<size_t>(kMaxMessageBytes));

  const std::vector<std::string> plan = {"plan",    "--map", id,           "--from",
                                         "500,500", "--to",  "19500,11500"};
  auto plan_with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = plan;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  auto plan_on = [&](const std::string& map, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"plan", "--map", map, "--from", "1,1", "--to", "2,2"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  auto batch = [&](const std::string& map, const std::string& scen = kTinyScen) {
    return std::vector<std::string>{"plan-batch", "--map", map, "--scen", scen};
  };
  const std::vector<Case> cases = {
      // register: bad map files, decoded by the server.
      {"NaN width", true, {"register", f["nan.json"]}, 1, "INVALID_ARGUMENT"},
      {"negative width", true, {"register", f["negative.json"]}, 1, "INVALID_ARGUMENT"},
      {"zero width and height", true, {"register", f["zero.json"]}, 1, "INVALID_ARGUMENT"},
      {"infinite width", true, {"register", f["infinite.json"]}, 1, "INVALID_ARGUMENT"},
      {"obstacle min > max", true, {"register", f["inverted.json"]}, 1, "INVALID_ARGUMENT"},
      {"truncated JSON", true, {"register", f["truncated.json"]}, 1, "INVALID_ARGUMENT"},
      {"empty file", true, {"register", f["empty.json"]}, 1, "INVALID_ARGUMENT"},
      {"message over --max-message-bytes",
       true,
       {"register", f["big.json"]},
       1,
       "RESOURCE_EXHAUSTED"},
      {"10^9 x 10^9 MovingAI grid", true, {"register", f["huge.map"]}, 1, "RESOURCE_EXHAUSTED"},
      {"zero-width MovingAI grid", true, {"register", f["zero.map"]}, 1, "INVALID_ARGUMENT"},
      {"negative MovingAI height", true, {"register", f["negative.map"]}, 1, "INVALID_ARGUMENT"},
      {"truncated PGM", true, {"register", f["maps/trunc.yaml"]}, 1, "INVALID_ARGUMENT"},
      {"zero ROS resolution", true, {"register", f["maps/zero_res.yaml"]}, 1, "INVALID_ARGUMENT"},
      {"negative ROS resolution",
       true,
       {"register", f["maps/neg_res.yaml"]},
       1,
       "INVALID_ARGUMENT"},
      {"YAML image escaping with ../", true, {"register", f["maps/escape.yaml"]}, 1, "escapes"},
      {"YAML image at an absolute path",
       true,
       {"register", f["maps/absolute.yaml"]},
       1,
       "absolute"},
      {"YAML image missing", true, {"register", f["maps/missing.yaml"]}, 1, "NOT_FOUND"},
      {"YAML without image", true, {"register", f["maps/noimage.yaml"]}, 1, "image"},
      {"map file that does not exist",
       true,
       {"register", dir_.File("nothere.json")},
       1,
       "NOT_FOUND"},
      {"raster over --max-map-cells",
       true,
       {"register", kWarehouse, "--raster-resolution", "0.5"},
       1,
       "RESOURCE_EXHAUSTED"},
      {"negative robot radius",
       true,
       {"register", kWarehouse, "--robot-radius", "-1"},
       2,
       "--robot-radius"},
      {"NaN robot radius",
       true,
       {"register", kWarehouse, "--robot-radius", "nan"},
       2,
       "--robot-radius"},
      // plan: bad numbers, caught by the CLI (2) or answered by the server (1).
      {"infinite start", true, plan_on(id, {"--from", "inf,1"}), 2, "--from"},
      {"-infinite goal", true, plan_on(id, {"--to", "1,-inf"}), 2, "--to"},
      {"overflowing coordinate", true, plan_on(id, {"--from", "1e400,0"}), 2, "--from"},
      {"NaN goal", true, plan_on(id, {"--to", "nan,nan"}), 2, "--to"},
      {"W = 10^6", true, plan_with({"--window", "1000000"}), 1, "INVALID_ARGUMENT"},
      {"W = 16", true, plan_with({"--window", "16"}), 1, "INVALID_ARGUMENT"},
      {"negative W", true, plan_with({"--window", "-1"}), 2, "--window"},
      {"cell larger than the map", true, plan_with({"--cell", "1e9"}), 1, "INVALID_ARGUMENT"},
      {"infinite cell", true, plan_with({"--cell", "inf"}), 2, "--cell"},
      {"negative goal tolerance", true, plan_with({"--goal-tolerance", "-1"}), 2,
       "--goal-tolerance"},
      {"infinite planning radius", true, plan_with({"--robot-radius", "inf"}), 2, "--robot-radius"},
      {"unknown planner", true, plan_with({"--planner", "rrt"}), 2, "rrt"},
      {"unknown map id", true, plan_on(unknown), 1, "NOT_FOUND"},
      {"malformed map id", true, plan_on("../../etc/passwd"), 1, "INVALID_ARGUMENT"},
      {"deleted map id", true, plan_on(deleted), 1, "NOT_FOUND"},
      // plan: query-level failures are a status line.
      {"start inside an obstacle",
       true,
       {"plan", "--map", id, "--from", "14100,1000", "--to", "19500,11500", "--json"},
       1,
       "START_OCCUPIED",
       true},
      {"goal outside the map",
       true,
       {"plan", "--map", id, "--from", "500,500", "--to", "30000,1000", "--json"},
       1,
       "GOAL_OUTSIDE_MAP",
       true},
      // get / delete.
      {"get an unknown id", true, {"get", unknown}, 1, "NOT_FOUND"},
      {"get a malformed id", true, {"get", "m_zz"}, 1, "INVALID_ARGUMENT"},
      {"delete twice", true, {"delete", deleted}, 1, "NOT_FOUND"},
      {"delete a malformed id", true, {"delete", "../x"}, 1, "INVALID_ARGUMENT"},
      {"delete without an id", true, {"delete"}, 2, "delete"},
      // plan-batch, offline.
      {"offline: infinite scenario point", false, batch(kTinyWorld, f["inf.scen"]), 1, "line 2"},
      {"offline: zero-size world", false, batch(f["zero.json"]), 1, "width"},
      {"offline: YAML image at an absolute path", false, batch(f["maps/absolute.yaml"]), 1,
       "absolute"},
      {"offline: zero ROS resolution", false, batch(f["maps/zero_res.yaml"]), 1, "resolution"},
      {"offline: empty map file", false, batch(f["empty.json"]), 1, "error"},
      {"offline: NaN robot radius",
       false,
       {"plan-batch", "--map", kTinyWorld, "--scen", kTinyScen, "--robot-radius", "nan"},
       2,
       "--robot-radius"},
  };
  EXPECT_GE(cases.size(), 30u);
  for (const Case& c : cases) {
    SCOPED_TRACE(absl::StrCat(c.what, ": dpnav ", absl::StrJoin(c.args, " ")));
    const CommandResult r = Dpnav(c.server, c.args);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err << r.out;
    if (c.status_line) {
      ASSERT_EQ(CountLines(r.out), 1) << r.out;
      const auto line = nlohmann::json::parse(r.out);
      EXPECT_EQ(line["status"], c.fragment);
      EXPECT_FALSE(line["message"].get<std::string>().empty());
      continue;
    }
    EXPECT_EQ(CountLines(r.err), 1) << r.err;
    EXPECT_TRUE(absl::StrContains(r.err, "error")) << r.err;
    EXPECT_TRUE(absl::StrContains(r.err, c.fragment)) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  ::testing::Test::RecordProperty("cases", static_cast<int>(cases.size()));

  // Nothing was registered by a failed case, and the server still plans.
  r = Dpnav(true, {"maps"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(CountLines(r.out), 1) << r.out;
  r = Dpnav(true, plan);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // W = 0 is not an error: it is the default.
  r = Dpnav(true, plan_with({"--window", "0"}));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace dpnav
