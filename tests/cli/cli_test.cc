// End-to-end tests of the `dpnav` binary: runs it on the small files in
// tests/data/cli/ and on malformed inputs, and checks the JSON-lines contract
// (README "Batch CLI"), statuses and exit codes.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "testing/param_name.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

const std::string kBinary = dpnav::testing::BinaryPath("client/cli/dpnav");
const std::string kData = dpnav::testing::SourcePath("tests/data/cli");

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

class Dir {
 public:
  Dir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / absl::StrCat("dpnav_cli_test_", ::getpid(), "_", counter++);
    fs::create_directories(path_);
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Write(const std::string& name, const std::string& content) const {
    std::ofstream(path_ / name, std::ios::binary) << content;
    return (path_ / name).string();
  }
  std::string Copy(const std::string& from_data) const {
    fs::copy_file(fs::path(kData) / from_data, path_ / from_data);
    return (path_ / from_data).string();
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
  std::vector<json> out_lines;  // stdout parsed line by line.
};

CliRun RunDpnav(const std::vector<std::string>& args, bool json_lines = false) {
  Dir tmp;
  const fs::path out = tmp.path() / "stdout", err = tmp.path() / "stderr";
  std::vector<std::string> quoted = {Quote(kBinary)};
  for (const auto& a : args) quoted.push_back(Quote(a));
  const std::string cmd = absl::StrCat(absl::StrJoin(quoted, " "), " > ", Quote(out.string()),
                                       " 2> ", Quote(err.string()), " < /dev/null");
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(out);
  r.err = Slurp(err);
  if (!json_lines) return r;
  for (absl::string_view line : absl::StrSplit(r.out, '\n', absl::SkipEmpty())) {
    r.out_lines.push_back(json::parse(line));  // Throws (fails the test) when malformed.
  }
  return r;
}

std::vector<std::string> Lines(const std::string& s) {
  return absl::StrSplit(s, '\n', absl::SkipEmpty());
}

// Plans `scen` on `map` and checks the contract's structure.
CliRun PlanBatch(const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"plan-batch"};
  args.insert(args.end(), extra.begin(), extra.end());
  return RunDpnav(args, /*json_lines=*/true);
}

void ExpectOkLine(const json& line, int id, double expected_length, const json& start,
                  const json& goal) {
  ASSERT_EQ(line.at("status"), "OK") << line.dump();
  EXPECT_EQ(line.at("id"), id);
  // The contract's keys, in order.
  std::vector<std::string> keys;
  for (auto it = line.begin(); it != line.end(); ++it) keys.push_back(it.key());
  EXPECT_THAT(keys, ::testing::UnorderedElementsAre("id", "status", "length", "path", "time_us",
                                                    "initial_length"));
  const json& path = line.at("path");
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), start);
  EXPECT_EQ(path.back(), goal);
  double len = 0;
  for (size_t k = 1; k < path.size(); ++k) {
    len += std::hypot(path[k][0].get<double>() - path[k - 1][0].get<double>(),
                      path[k][1].get<double>() - path[k - 1][1].get<double>());
  }
  EXPECT_NEAR(line.at("length").get<double>(), len, 1e-9 * (1 + len));
  EXPECT_NEAR(len, expected_length, 1e-6);
  EXPECT_GE(line.at("time_us").get<double>(), 0);
  EXPECT_GE(line.at("initial_length").get<double>(), len - 1e-9);
}

void ExpectMapInfo(const CliRun& r, const std::string& name) {
  const std::vector<std::string> err = Lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  const json info = json::parse(err[0]);
  EXPECT_EQ(info.at("map"), name);
  EXPECT_GE(info.at("prepare_ms").get<double>(), 0);
  ASSERT_EQ(info.at("raster").size(), 2u);
  EXPECT_GT(info.at("raster")[0].get<int>(), 0);
  EXPECT_GT(info.at("raster")[1].get<int>(), 0);
  EXPECT_TRUE(info.at("skeleton_vertices").is_number_unsigned());
  EXPECT_TRUE(info.at("skeleton_arcs").is_number_unsigned());
}

TEST(PlanBatch, RectWorldVisibility) {
  const CliRun r = PlanBatch({"--map", kData + "/tiny_world.json", "--scen",
                              kData + "/tiny_world.scen", "--planner", "visibility"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectMapInfo(r, "tiny_world");
  ASSERT_EQ(r.out_lines.size(), 4u) << r.out;
  ExpectOkLine(r.out_lines[0], 0, 2 * std::hypot(30, 10) + 20, json::array({10, 30}),
               json::array({90, 30}));
  ExpectOkLine(r.out_lines[1], 1, 80, json::array({10, 10}), json::array({90, 10}));
  EXPECT_EQ(r.out_lines[2].at("id"), 2);
  EXPECT_EQ(r.out_lines[2].at("status"), "START_OCCUPIED");
  EXPECT_FALSE(r.out_lines[2].at("message").get<std::string>().empty());
  EXPECT_FALSE(r.out_lines[2].contains("path"));
  EXPECT_EQ(r.out_lines[3].at("status"), "GOAL_OUTSIDE_MAP");
}

TEST(PlanBatch, MovingAiUsesCellCentres) {
  const CliRun r = PlanBatch(
      {"--map", kData + "/tiny.map", "--scen", kData + "/tiny.scen", "--planner", "visibility"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectMapInfo(r, "tiny");
  ASSERT_EQ(r.out_lines.size(), 4u) << r.out;
  ExpectOkLine(r.out_lines[0], 0, std::hypot(1.5, 1.5) + 1 + std::hypot(0.5, 1.5),
               json::array({1.5, 2.5}), json::array({4.5, 2.5}));
  EXPECT_EQ(r.out_lines[1].at("status"), "NO_PATH");  // The goal cell is walled in.
  EXPECT_EQ(r.out_lines[2].at("status"), "START_OCCUPIED");
  ExpectOkLine(r.out_lines[3], 3, 7, json::array({0.5, 0.5}), json::array({7.5, 0.5}));
}

TEST(PlanBatch, RosMapWorldFrameAndUnknownCells) {
  const std::vector<std::string> base = {"--map",     kData + "/tiny_ros.yaml",
                                         "--scen",    kData + "/tiny_ros.scen",
                                         "--planner", "visibility"};
  const CliRun r = PlanBatch(base);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectMapInfo(r, "tiny_ros");
  ASSERT_EQ(r.out_lines.size(), 2u) << r.out;
  ExpectOkLine(r.out_lines[0], 0, 2 * std::hypot(0.25, 0.25) + 1, json::array({-0.75, 0.25}),
               json::array({0.75, 0.25}));
  EXPECT_EQ(r.out_lines[1].at("status"), "GOAL_OCCUPIED");  // Unknown is blocked.

  std::vector<std::string> free_args = base;
  free_args.push_back("--unknown-is-free");
  const CliRun f = PlanBatch(free_args);
  ASSERT_EQ(f.exit_code, 0) << f.err;
  ASSERT_EQ(f.out_lines.size(), 2u) << f.out;
  ExpectOkLine(f.out_lines[1], 1, std::hypot(2, 0.5), json::array({-0.75, -0.75}),
               json::array({1.25, -0.25}));
}

TEST(PlanBatch, LimitAndRobotRadius) {
  const CliRun r =
      PlanBatch({"--map", kData + "/tiny_world.json", "--scen", kData + "/tiny_world.scen",
                 "--planner", "visibility", "--limit", "1", "--robot-radius", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.out_lines.size(), 1u) << r.out;
  // The box grows to [35, 65] x [15, 45].
  ExpectOkLine(r.out_lines[0], 0, 2 * std::hypot(25, 15) + 30, json::array({10, 30}),
               json::array({90, 30}));
}

TEST(PlanBatch, EveryPlannerAnswersEveryQueryInOrder) {
  for (const char* planner : {"dp_plus", "dp", "skeleton", "visibility"}) {
    const CliRun r = PlanBatch({"--map", kData + "/tiny_world.json", "--scen",
                                kData + "/tiny_world.scen", "--planner", planner});
    ASSERT_EQ(r.exit_code, 0) << planner << ": " << r.err;
    ASSERT_EQ(r.out_lines.size(), 4u) << planner;
    for (int k = 0; k < 4; ++k) EXPECT_EQ(r.out_lines[k].at("id"), k) << planner;
    EXPECT_EQ(r.out_lines[2].at("status"), "START_OCCUPIED") << planner;
    EXPECT_EQ(r.out_lines[3].at("status"), "GOAL_OUTSIDE_MAP") << planner;
  }
}

// ---- Exit codes and one-line errors --------------------------------------------------

void ExpectOneLineError(const CliRun& r, int code, const std::string& fragment) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const std::vector<std::string> err = Lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_THAT(err[0], HasSubstr("error")) << r.err;
  EXPECT_THAT(err[0], HasSubstr(fragment)) << r.err;
}

struct UsageCase {
  const char* what;
  std::vector<std::string> args;
  const char* fragment;  // In the one error line.
};

void PrintTo(const UsageCase& c, std::ostream* os) { *os << c.what; }

class PlanBatchUsageErrors : public ::testing::TestWithParam<UsageCase> {};

TEST_P(PlanBatchUsageErrors, ExitTwoWithOneLine) {
  const UsageCase& c = GetParam();
  SCOPED_TRACE(absl::StrJoin(c.args, " "));
  ExpectOneLineError(RunDpnav(c.args), 2, c.fragment);
}

const std::string kMap = kData + "/tiny_world.json";
const std::string kScen = kData + "/tiny_world.scen";

INSTANTIATE_TEST_SUITE_P(
    Rows, PlanBatchUsageErrors,
    ::testing::ValuesIn(std::vector<UsageCase>{
        {"no map", {"plan-batch"}, "--map"},
        {"no scenario", {"plan-batch", "--map", kMap}, "--scen"},
        {"unknown planner",
         {"plan-batch", "--map", kMap, "--scen", kScen, "--planner", "astar"},
         "astar"},
        {"W 0", {"plan-batch", "--map", kMap, "--scen", kScen, "--window", "0"}, "--window"},
        {"W 10^6",
         {"plan-batch", "--map", kMap, "--scen", kScen, "--window", "1000000"},
         "--window"},
        {"even W", {"plan-batch", "--map", kMap, "--scen", kScen, "--window", "4"}, "--window"},
        {"W as text",
         {"plan-batch", "--map", kMap, "--scen", kScen, "--window", "three"},
         "--window"},
        {"negative cell", {"plan-batch", "--map", kMap, "--scen", kScen, "--cell", "-1"}, "--cell"},
        {"NaN cell", {"plan-batch", "--map", kMap, "--scen", kScen, "--cell", "nan"}, "--cell"},
        {"negative radius",
         {"plan-batch", "--map", kMap, "--scen", kScen, "--robot-radius", "-1"},
         "--robot-radius"},
        {"infinite radius",
         {"plan-batch", "--map", kMap, "--scen", kScen, "--robot-radius", "inf"},
         "--robot-radius"},
        {"zero limit", {"plan-batch", "--map", kMap, "--scen", kScen, "--limit", "0"}, "--limit"},
        {"unknown flag", {"plan-batch", "--map", kMap, "--scen", kScen, "--bogus", "1"}, "--bogus"},
        {"stray argument", {"plan-batch", "--map", kMap, "--scen", kScen, "stray"}, "stray"},
        {"map given twice", {"plan-batch", "--map", kMap, "--map", kMap, "--scen", kScen}, "twice"},
        {"flag without its value", {"plan-batch", "--map", kMap, "--scen"}, "--scen"},
        {"unknown command", {"frobnicate"}, "frobnicate"},
        {"paper tables without worlds", {"paper-tables"}, "--worlds"},
        {"paper tables zero repeats",
         {"paper-tables", "--worlds", kData, "--repeat", "0"},
         "--repeat"},
        {"paper tables even W", {"paper-tables", "--worlds", kData, "--window", "2"}, "--window"},
    }),
    [](const ::testing::TestParamInfo<UsageCase>& info) {
      return ::dpnav::testing::ParamTestName(info.param.what);
    });

TEST(PlanBatch, NoCommandIsAUsageErrorAndHelpIsNot) {
  EXPECT_EQ(RunDpnav({}).exit_code, 2);
  EXPECT_EQ(RunDpnav({"help"}).exit_code, 0);
  EXPECT_EQ(RunDpnav({"plan-batch", "--help"}).exit_code, 0);
}

// A malformed plan-batch input: the map and scenario files, each either a
// file of tests/data/cli, a name under the row's directory ("{d}/NAME") or a
// file written there for the row (`write`: name and content), and what the one
// error line names.
struct MalformedCase {
  const char* what;
  std::string map, scen;
  const char* fragment;
  std::vector<std::pair<std::string, std::string>> write = {};
};

void PrintTo(const MalformedCase& c, std::ostream* os) { *os << c.what; }

class PlanBatchMalformedInputs : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(PlanBatchMalformedInputs, ExitNonZeroWithOneLine) {
  const MalformedCase& c = GetParam();
  Dir d;
  // The ROS maps' shared image (truncated), and the row's own files.
  d.Write("sub.pgm", "P5\n6 4\n255\n\x01\x02");
  for (const auto& [name, content] : c.write) d.Write(name, content);
  auto resolve = [&](const std::string& f) {
    return absl::StartsWith(f, "{d}/") ? (d.path() / f.substr(4)).string() : f;
  };
  const std::string map = resolve(c.map), scen = resolve(c.scen);
  SCOPED_TRACE(map + " " + scen);
  ExpectOneLineError(PlanBatch({"--map", map, "--scen", scen, "--planner", "visibility"}), 1,
                     c.fragment);
}

INSTANTIATE_TEST_SUITE_P(
    Rows, PlanBatchMalformedInputs,
    ::testing::ValuesIn(std::vector<MalformedCase>{
        {"absent map", "{d}/absent.json", kScen, "NOT_FOUND"},
        {"unknown extension", "{d}/w.txt", kScen, "extension", {{"w.txt", "x"}}},
        {"NaN width",
         "{d}/nan.json",
         kScen,
         "width",
         {{"nan.json", R"({"width": "NaN", "height": 10})"}}},
        {"negative width",
         "{d}/neg.json",
         kScen,
         "width",
         {{"neg.json", R"({"width": -1, "height": 10})"}}},
        {"truncated JSON",
         "{d}/trunc.json",
         kScen,
         "INVALID_ARGUMENT",
         {{"trunc.json", R"({"width": 10, "height": )"}}},
        {"10^9 x 10^9 MovingAI",
         "{d}/huge.map",
         kScen,
         "RESOURCE_EXHAUSTED",
         {{"huge.map", "type octile\nheight 1000000000\nwidth 1000000000\nmap\n"}}},
        {"short MovingAI row",
         "{d}/short.map",
         kScen,
         "row",
         {{"short.map", "type octile\nheight 2\nwidth 3\nmap\n...\n..\n"}}},
        {"MovingAI height as text",
         "{d}/hdr.map",
         kScen,
         "height",
         {{"hdr.map", "type octile\nheight x\nwidth 3\nmap\n...\n"}}},
        {"truncated PGM",
         "{d}/bad_image.yaml",
         kScen,
         "truncated",
         {{"bad_image.yaml", "image: sub.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"}}},
        {"YAML image escaping",
         "{d}/escape.yaml",
         kScen,
         "escapes",
         {{"escape.yaml", "image: ../tiny_ros.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n"}}},
        {"YAML without image",
         "{d}/noimage.yaml",
         kScen,
         "image",
         {{"noimage.yaml", "resolution: 0.5\norigin: [0, 0, 0]\n"}}},
        {"YAML without resolution",
         "{d}/nores.yaml",
         kScen,
         "resolution",
         {{"nores.yaml", "image: sub.pgm\norigin: [0, 0, 0]\n"}}},
        {"YAML unknown mode",
         "{d}/mode.yaml",
         kScen,
         "mode",
         {{"mode.yaml", "image: sub.pgm\nresolution: 1\norigin: [0, 0, 0]\nmode: magic\n"}}},
        {"NaN scenario point",
         kMap,
         "{d}/nan.scen",
         "line 2",
         {{"nan.scen", "version 1\n0 m 1 1 nan 0 1 1 1\n"}}},
        {"short scenario line",
         kMap,
         "{d}/short.scen",
         "line 1",
         {{"short.scen", "0 m 1 1 0 0 1 1\n"}}},
        {"absent scenario", kMap, "{d}/absent.scen", "NOT_FOUND"},
    }),
    [](const ::testing::TestParamInfo<MalformedCase>& info) {
      return ::dpnav::testing::ParamTestName(info.param.what);
    });

TEST(PlanBatch, NanQueryPointIsAFailedQueryNotACrash) {
  // A scenario line must have finite numbers, so NaN is a malformed file;
  // out-of-range finite points are typed per-query failures instead.
  Dir d;
  const std::string scen = d.Write("far.scen", "0 m 1 1 1e300 0 10 10 0\n0 m 1 1 10 10 10 10 0\n");
  const CliRun r =
      PlanBatch({"--map", kData + "/tiny_world.json", "--scen", scen, "--planner", "visibility"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.out_lines.size(), 2u);
  EXPECT_EQ(r.out_lines[0].at("status"), "START_OUTSIDE_MAP");
  EXPECT_EQ(r.out_lines[1].at("status"), "OK");  // Start == goal.
}

// ---- paper-tables ------------------------------------------------------------------------

TEST(PaperTables, SmallFolder) {
  Dir d;
  // Two worlds named as the paper's, each with its queries.
  fs::copy_file(fs::path(kData) / "tiny_world.json", d.path() / "rect-001-t.json");
  fs::copy_file(fs::path(kData) / "tiny_world.scen", d.path() / "rect-001-t.scen");
  d.Write("rect-002-t.json",
          R"({"name": "two", "width": 100, "height": 60, "obstacles": [
              {"min_x": 20, "min_y": 0, "max_x": 30, "max_y": 40},
              {"min_x": 60, "min_y": 20, "max_x": 70, "max_y": 60}]})");
  d.Write("rect-002-t.scen", "0 two 100 60 5 5 95 55 0\n0 two 100 60 5 55 95 5 0\n");
  d.Write("notes.json", "{}");  // Not a world by name: ignored.
  const CliRun r = RunDpnav({"paper-tables", "--worlds", d.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Table 1"));
  EXPECT_THAT(r.out, HasSubstr("Table 2"));
  EXPECT_THAT(r.out, HasSubstr("| 1 |"));
  EXPECT_THAT(r.out, HasSubstr("| 2 |"));
  EXPECT_THAT(r.out, HasSubstr("average"));
  // World 1's failing queries (start occupied, goal outside) are listed.
  EXPECT_THAT(r.out, HasSubstr("START_OCCUPIED"));
  // Row of world 1: V-graph mean over its two answered queries.
  const double v1 = (2 * std::hypot(30, 10) + 20 + 80) / 2;
  EXPECT_THAT(r.out, HasSubstr(absl::StrFormat("| %.1f |", v1)));
}

TEST(PaperTables, EmptyOrMissingFolder) {
  Dir d;
  ExpectOneLineError(RunDpnav({"paper-tables", "--worlds", d.path().string()}), 1, "rect-NNN");
  ExpectOneLineError(RunDpnav({"paper-tables", "--worlds", d.path().string() + "/none"}), 1,
                     "not a directory");
}

TEST(SharedData, PaperWorldFirstQueriesWithVisibility) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string base = shared + "/worlds/paper/rect-005-s2026";
  const CliRun r =
      PlanBatch({"--map", base + ".json", "--scen", base + ".scen", "--planner", "visibility"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectMapInfo(r, "rect-005-s2026");
  ASSERT_EQ(r.out_lines.size(), 10u);
  // The .scen's optimum is the exact visibility-graph length.
  std::ifstream in(base + ".scen");
  std::string line;
  std::getline(in, line);  // version
  for (int k = 0; k < 10 && std::getline(in, line); ++k) {
    std::vector<std::string> f = absl::StrSplit(line, '\t');
    ASSERT_EQ(f.size(), 9u);
    ASSERT_EQ(r.out_lines[k].at("status"), "OK") << r.out_lines[k].dump();
    EXPECT_NEAR(r.out_lines[k].at("length").get<double>(), std::stod(f[8]), 1e-3);
  }
}

// The reference optima in ../shared were computed with map_server's cell
// rules in ROS's frame and with cell centres on MovingAI maps: the exact
// visibility planner matching them checks the readers' conventions end to end.
TEST(SharedData, RosAndMovingAiMapsMatchTheReferenceOptima) {
  DPNAV_REQUIRE_SHARED(shared);
  const struct {
    std::string map, scen, optima;  // optima: "" = the .scen's last column.
    size_t limit;
  } cases[] = {
      {"maps/ros/depot.yaml", "maps/ros/depot.scen", "", 50},
      {"maps/ros/warehouse.yaml", "maps/ros/warehouse.scen", "", 50},
      {"maps/ros/aws_small_warehouse_002/map.yaml", "maps/ros/aws_small_warehouse_002/map.scen", "",
       50},
      {"maps/movingai/den520d.map", "maps/movingai/den520d-random-1.scen",
       "maps/movingai/den520d-random-1.scen.optimal.csv", 50},
      {"maps/movingai/maze-128-128-2.map", "maps/movingai/maze-128-128-2-even-1.scen",
       "maps/movingai/maze-128-128-2-even-1.scen.optimal.csv", 50},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.map);
    if (!fs::exists(shared + "/" + c.map)) continue;
    const CliRun r = PlanBatch({"--map", shared + "/" + c.map, "--scen", shared + "/" + c.scen,
                                "--planner", "visibility", "--limit", std::to_string(c.limit)});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(r.out_lines.size(), c.limit);
    std::vector<double> optima;
    std::ifstream in(shared + "/" + (c.optima.empty() ? c.scen : c.optima));
    std::string line;
    std::getline(in, line);  // "version 1" or the CSV header.
    while (optima.size() < c.limit && std::getline(in, line)) {
      std::vector<std::string> f =
          absl::StrSplit(line, absl::ByAnyChar(c.optima.empty() ? " \t" : ","), absl::SkipEmpty());
      optima.push_back(std::stod(f.back()));
    }
    ASSERT_EQ(optima.size(), c.limit);
    for (size_t k = 0; k < c.limit; ++k) {
      ASSERT_EQ(r.out_lines[k].at("status"), "OK") << r.out_lines[k].dump();
      EXPECT_NEAR(r.out_lines[k].at("length").get<double>(), optima[k], 1e-5 * (1 + optima[k]))
          << "query " << k;
    }
  }
}

}  // namespace
}  // namespace dpnav
