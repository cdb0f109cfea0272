// The bad-input table through the CLI (the real `dpnav` binary): the
// malformed inputs a user can type or hand over as files, sent to an
// in-process server on loopback (`dpnav --server ADDR register|plan|get|
// delete`) or planned offline (`dpnav plan-batch`). Each row is its own test,
// named after it, with its own server; it asserts the exit
// code (2: bad flags, caught before any call; 1: the call or the input
// failed), exactly one line on stderr naming the error -- the server's status
// code for an RPC error -- and nothing on stdout; query-level failures
// (`plan --json`) assert instead the exit 1 and the one status line on
// stdout. The flag tables in cli_test.cc and cli_server_test.cc cover the
// usage errors; this table covers bad values and bad files. After each row the
// server still plans and holds only the map registered for the row.
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/client/client_test_util.h"
#include "tests/testing/param_name.h"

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

// Placeholders in a row's arguments, replaced when the row runs: the id of
// the registered map, of a deleted one, and of one never registered; the
// paths of the bad files the fixture writes ("{f:NAME}") and of a file in its
// directory that does not exist ("{absent}").
constexpr char kId[] = "{id}";
constexpr char kDeleted[] = "{deleted}";
constexpr char kUnknown[] = "{unknown}";
constexpr char kAbsent[] = "{absent}";
std::string F(const std::string& name) { return absl::StrCat("{f:", name, "}"); }

struct Case {
  std::string what;
  bool server;                    // `dpnav --server ADDR ...`; else offline.
  std::vector<std::string> args;  // With the placeholders above.
  int exit_code;
  std::string fragment;      // In the one error line (or the status line).
  bool status_line = false;  // A query-level failure: one JSON line on stdout.
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.what; }

const std::vector<std::string> kPlan = {"plan",    "--map", kId,          "--from",
                                        "500,500", "--to",  "19500,11500"};
std::vector<std::string> PlanWith(std::vector<std::string> extra) {
  std::vector<std::string> a = kPlan;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
std::vector<std::string> PlanOn(const std::string& map, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"plan", "--map", map, "--from", "1,1", "--to", "2,2"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
std::vector<std::string> Batch(const std::string& map, const std::string& scen = kTinyScen) {
  return std::vector<std::string>{"plan-batch", "--map", map, "--scen", scen};
}

// The rows.
const std::vector<Case>& BadInputCases() {
  static const auto* const cases = new std::vector<Case>{
      // register: bad map files, decoded by the server.
      {"NaN width", true, {"register", F("nan.json")}, 1, "INVALID_ARGUMENT"},
      {"negative width", true, {"register", F("negative.json")}, 1, "INVALID_ARGUMENT"},
      {"zero width and height", true, {"register", F("zero.json")}, 1, "INVALID_ARGUMENT"},
      {"infinite width", true, {"register", F("infinite.json")}, 1, "INVALID_ARGUMENT"},
      {"obstacle min > max", true, {"register", F("inverted.json")}, 1, "INVALID_ARGUMENT"},
      {"truncated JSON", true, {"register", F("truncated.json")}, 1, "INVALID_ARGUMENT"},
      {"empty file", true, {"register", F("empty.json")}, 1, "INVALID_ARGUMENT"},
      {"message over --max-message-bytes",
       true,
       {"register", F("big.json")},
       1,
       "RESOURCE_EXHAUSTED"},
      {"10^9 x 10^9 MovingAI grid", true, {"register", F("huge.map")}, 1, "RESOURCE_EXHAUSTED"},
      {"zero-width MovingAI grid", true, {"register", F("zero.map")}, 1, "INVALID_ARGUMENT"},
      {"negative MovingAI height", true, {"register", F("negative.map")}, 1, "INVALID_ARGUMENT"},
      {"truncated PGM", true, {"register", F("maps/trunc.yaml")}, 1, "INVALID_ARGUMENT"},
      {"zero ROS resolution", true, {"register", F("maps/zero_res.yaml")}, 1, "INVALID_ARGUMENT"},
      {"negative ROS resolution",
       true,
       {"register", F("maps/neg_res.yaml")},
       1,
       "INVALID_ARGUMENT"},
      {"YAML image escaping with ../", true, {"register", F("maps/escape.yaml")}, 1, "escapes"},
      {"YAML image at an absolute path",
       true,
       {"register", F("maps/absolute.yaml")},
       1,
       "absolute"},
      {"YAML image missing", true, {"register", F("maps/missing.yaml")}, 1, "NOT_FOUND"},
      {"YAML without image", true, {"register", F("maps/noimage.yaml")}, 1, "image"},
      {"map file that does not exist", true, {"register", kAbsent}, 1, "NOT_FOUND"},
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
      {"infinite start", true, PlanOn(kId, {"--from", "inf,1"}), 2, "--from"},
      {"-infinite goal", true, PlanOn(kId, {"--to", "1,-inf"}), 2, "--to"},
      {"overflowing coordinate", true, PlanOn(kId, {"--from", "1e400,0"}), 2, "--from"},
      {"NaN goal", true, PlanOn(kId, {"--to", "nan,nan"}), 2, "--to"},
      {"W = 10^6", true, PlanWith({"--window", "1000000"}), 1, "INVALID_ARGUMENT"},
      {"W = 16", true, PlanWith({"--window", "16"}), 1, "INVALID_ARGUMENT"},
      {"negative W", true, PlanWith({"--window", "-1"}), 2, "--window"},
      {"cell larger than the map", true, PlanWith({"--cell", "1e9"}), 1, "INVALID_ARGUMENT"},
      {"infinite cell", true, PlanWith({"--cell", "inf"}), 2, "--cell"},
      {"negative goal tolerance", true, PlanWith({"--goal-tolerance", "-1"}), 2,
       "--goal-tolerance"},
      {"infinite planning radius", true, PlanWith({"--robot-radius", "inf"}), 2, "--robot-radius"},
      {"unknown planner", true, PlanWith({"--planner", "rrt"}), 2, "rrt"},
      {"unknown map id", true, PlanOn(kUnknown), 1, "NOT_FOUND"},
      {"malformed map id", true, PlanOn("../../etc/passwd"), 1, "INVALID_ARGUMENT"},
      {"deleted map id", true, PlanOn(kDeleted), 1, "NOT_FOUND"},
      // plan: query-level failures are a status line.
      {"start inside an obstacle",
       true,
       {"plan", "--map", kId, "--from", "14100,1000", "--to", "19500,11500", "--json"},
       1,
       "START_OCCUPIED",
       true},
      {"goal outside the map",
       true,
       {"plan", "--map", kId, "--from", "500,500", "--to", "30000,1000", "--json"},
       1,
       "GOAL_OUTSIDE_MAP",
       true},
      // get / delete.
      {"get an unknown id", true, {"get", kUnknown}, 1, "NOT_FOUND"},
      {"get a malformed id", true, {"get", "m_zz"}, 1, "INVALID_ARGUMENT"},
      {"delete twice", true, {"delete", kDeleted}, 1, "NOT_FOUND"},
      {"delete a malformed id", true, {"delete", "../x"}, 1, "INVALID_ARGUMENT"},
      {"delete without an id", true, {"delete"}, 2, "delete"},
      // plan-batch, offline.
      {"offline: infinite scenario point", false, Batch(kTinyWorld, F("inf.scen")), 1, "line 2"},
      {"offline: zero-size world", false, Batch(F("zero.json")), 1, "width"},
      {"offline: YAML image at an absolute path", false, Batch(F("maps/absolute.yaml")), 1,
       "absolute"},
      {"offline: zero ROS resolution", false, Batch(F("maps/zero_res.yaml")), 1, "resolution"},
      {"offline: empty map file", false, Batch(F("empty.json")), 1, "error"},
      {"offline: NaN robot radius",
       false,
       {"plan-batch", "--map", kTinyWorld, "--scen", kTinyScen, "--robot-radius", "nan"},
       2,
       "--robot-radius"},
  };
  return *cases;
}

class CliBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    options.max_message_bytes = kMaxMessageBytes;
    options.max_map_cells = 1 << 20;
    server_ = dpnav::testing::StartLoopbackServer(options);
    ASSERT_NE(server_, nullptr);

    // Registered (so plan has a map), and one map deleted (for the second delete).
    auto r = Dpnav(true, {"register", kWarehouse});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    id_ = std::string(absl::StripTrailingAsciiWhitespace(r.out));
    r = Dpnav(true, {"register", kTinyWorld});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    deleted_ = std::string(absl::StripTrailingAsciiWhitespace(r.out));
    r = Dpnav(true, {"delete", deleted_});
    ASSERT_EQ(r.exit_code, 0) << r.err;

    // Map files, ROS ones in maps/ with a good image beside them and one
    // outside (so an escape fails for escaping, not for a missing file).
    const std::string outside = File("outside.pgm", Pgm());
    File("maps/good.pgm", Pgm());
    File("maps/trunc.pgm", "P5\n4 3\n255\n\xfe\xfe");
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
    for (const auto& [name, bytes] : files) files_[F(name)] = File(name, bytes);
    ASSERT_GT(big.size(), static_cast<size_t>(kMaxMessageBytes));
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

  // `args` with the placeholders replaced.
  std::vector<std::string> Resolve(std::vector<std::string> args) const {
    for (std::string& a : args) {
      if (a == kId) {
        a = id_;
      } else if (a == kDeleted) {
        a = deleted_;
      } else if (a == kUnknown) {
        a = "m_00112233445566778899aabbccddeeff";
      } else if (a == kAbsent) {
        a = dir_.File("nothere.json");
      } else if (absl::StartsWith(a, "{f:")) {
        a = files_.at(a);
      }
    }
    return args;
  }

  TempDir dir_;
  std::unique_ptr<server::Server> server_;
  std::string id_, deleted_;
  std::map<std::string, std::string> files_;  // Placeholder -> path.
};

class CliBadInputTable : public CliBadInputTest, public ::testing::WithParamInterface<Case> {};

TEST_P(CliBadInputTable, ExitsNonZeroWithOneLine) {
  const Case& c = GetParam();
  const std::vector<std::string> args = Resolve(c.args);
  {
    SCOPED_TRACE(absl::StrCat(c.what, ": dpnav ", absl::StrJoin(args, " ")));
    const CommandResult r = Dpnav(c.server, args);
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err << r.out;
    if (c.status_line) {
      ASSERT_EQ(CountLines(r.out), 1) << r.out;
      const auto line = nlohmann::json::parse(r.out);
      EXPECT_EQ(line["status"], c.fragment);
      EXPECT_FALSE(line["message"].get<std::string>().empty());
    } else {
      EXPECT_EQ(CountLines(r.err), 1) << r.err;
      EXPECT_TRUE(absl::StrContains(r.err, "error")) << r.err;
      EXPECT_TRUE(absl::StrContains(r.err, c.fragment)) << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
    }
  }
  // Nothing was registered by the failed row, and the server still plans.
  auto r = Dpnav(true, {"maps"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(CountLines(r.out), 1) << r.out;
  r = Dpnav(true, Resolve(kPlan));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Rows, CliBadInputTable, ::testing::ValuesIn(BadInputCases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return ::dpnav::testing::ParamTestName(info.param.what);
                         });

// W = 0 is not an error: it is the default.
TEST_F(CliBadInputTest, WindowZeroIsTheDefault) {
  const CommandResult r = Dpnav(true, Resolve(PlanWith({"--window", "0"})));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace dpnav
