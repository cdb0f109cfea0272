// End-to-end tests of `dpnav render`: runs the binary on small map files
// written here, parses the SVG with expat and the JSON line it prints, and
// checks exit codes on bad flags and bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "testing/test_support.h"
#include "tests/testing/param_name.h"
#include "tests/testing/svg_check.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

const std::string kBinary = dpnav::testing::BinaryPath("client/cli/dpnav");

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

class RenderCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per test; a table row's name ("Test/row") holds a '/'.
    std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(test.begin(), test.end(), '/', '_');
    dir_ = fs::temp_directory_path() / absl::StrCat("dpnav_render_cli_", ::getpid(), "_", test);
    fs::create_directories(dir_);
    // 100 x 50 with three rectangles.
    world_ = Write("small.json", R"({"name": "small <&> world", "width": 100, "height": 50,
        "obstacles": [{"min_x": 10, "min_y": 10, "max_x": 20, "max_y": 40},
                      {"min_x": 40, "min_y": 0, "max_x": 50, "max_y": 30},
                      {"min_x": 70, "min_y": 20, "max_x": 90, "max_y": 30}]})");
    // 12 x 6 MovingAI grid: a wall with a gap at the bottom.
    grid_ = Write("tiny.map",
                  "type octile\nheight 6\nwidth 12\nmap\n"
                  "............\n"
                  ".....@......\n"
                  ".....@......\n"
                  ".....@......\n"
                  ".....@......\n"
                  "............\n");
    grid_scen_ = Write("tiny.map.scen",
                       "version 1\n"
                       "0\ttiny.map\t12\t6\t1\t1\t10\t1\t10\n"
                       "0\ttiny.map\t12\t6\t0\t0\t11\t0\t11\n");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string Write(const std::string& name, const std::string& content) const {
    std::ofstream(dir_ / name, std::ios::binary) << content;
    return (dir_ / name).string();
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  struct Run {
    int exit_code = -1;
    std::string out, err;
    json info;  // The JSON line on stdout when there is one.
  };
  Run Render(const std::vector<std::string>& args) const {
    std::vector<std::string> quoted = {Quote(kBinary), "render"};
    for (const auto& a : args) quoted.push_back(Quote(a));
    const std::string cmd = absl::StrCat(absl::StrJoin(quoted, " "), " > ", Quote(Path("stdout")),
                                         " 2> ", Quote(Path("stderr")), " < /dev/null");
    const int status = std::system(cmd.c_str());
    Run r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = Slurp(Path("stdout"));
    r.err = Slurp(Path("stderr"));
    if (r.exit_code == 0 && !r.out.empty() && r.out[0] == '{') {
      r.info = json::parse(r.out);  // Throws (fails the test) when malformed.
    }
    return r;
  }

  fs::path dir_;
  std::string world_, grid_, grid_scen_;
};

using dpnav::testing::ParsedSvg;
using dpnav::testing::ParseSvgText;

TEST_F(RenderCommandTest, RectWorldWithPathsIterationsAndPng) {
  const bool have_png = std::system("command -v rsvg-convert > /dev/null 2>&1") == 0;
  std::vector<std::string> args = {"--map", world_,         "--from", "5,45",         "--to",
                                   "95,5",  "--iterations", "--out",  Path("out.svg")};
  if (have_png) args.insert(args.end(), {"--png", Path("out.png")});
  Run r = Render(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json& info = r.info;
  EXPECT_EQ(info.at("map"), "small");  // The file's stem.
  EXPECT_EQ(info.at("units"), "mm");
  ASSERT_EQ(info.at("paths").size(), 3u) << info.dump();
  EXPECT_EQ(info["paths"][0].at("label"), "skeleton (initial)");
  EXPECT_EQ(info["paths"][1].at("label"), "dp");
  EXPECT_EQ(info["paths"][2].at("label"), "dp_plus");
  const double initial = info["paths"][0].at("length");
  EXPECT_LE(info["paths"][1].at("length").get<double>(), initial);
  EXPECT_LE(info["paths"][2].at("length").get<double>(), initial);
  EXPECT_GE(info["paths"][2].at("length").get<double>(), std::hypot(90.0, 40.0) - 1e-9);

  const std::string text = Slurp(Path("out.svg"));
  EXPECT_EQ(info.at("svg_bytes").get<size_t>(), text.size());
  ParsedSvg svg = ParseSvgText(text);
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.root, "svg");
  EXPECT_EQ(svg.Count("obstacle"), 3u);
  EXPECT_EQ(svg.Count("path"), 3u);
  EXPECT_EQ(svg.Count("iteration"), info.at("iterations").get<size_t>());
  EXPECT_EQ(svg.Count("start"), 1u);
  EXPECT_EQ(svg.Count("goal"), 1u);
  EXPECT_EQ(svg.Count("skeleton-arcs"), info.at("skeleton_arcs").get<size_t>() > 0 ? 1u : 0u);
  EXPECT_EQ(svg.Count("skeleton-vertex"), info.at("skeleton_vertices").get<size_t>());
  if (have_png) {
    const std::string png = Slurp(Path("out.png"));
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
  }
}

TEST_F(RenderCommandTest, MovingAiGridIsDrawnYDownFromTheScenario) {
  Run r = Render({"--map", grid_, "--scen", grid_scen_, "--id", "0", "--planner", "dp_plus",
                  "--size", "120", "--out", Path("grid.svg")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.info.at("units"), "cells");
  ParsedSvg svg = ParseSvgText(Slurp(Path("grid.svg")));
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("grid-blocked"), 1u);
  ASSERT_EQ(svg.Count("start"), 1u);
  ASSERT_EQ(svg.Count("map-area"), 1u);
  // 120 px over 12 cells: 10 px per cell; the start is cell (1, 1), so its
  // centre is 15 px below the map area's top edge (y down, as in the file).
  const double top = std::stod(svg.by_class["map-area"][0].at("y"));
  const double left = std::stod(svg.by_class["map-area"][0].at("x"));
  EXPECT_DOUBLE_EQ(std::stod(svg.by_class["start"][0].at("cy")) - top, 15);
  EXPECT_DOUBLE_EQ(std::stod(svg.by_class["start"][0].at("cx")) - left, 15);
  EXPECT_DOUBLE_EQ(std::stod(svg.by_class["goal"][0].at("cx")) - left, 105);
}

TEST_F(RenderCommandTest, ThinningStepsAndRobotRadius) {
  Run r = Render({"--map", world_, "--thinning", "2", "--raster-resolution", "1", "--no-skeleton",
                  "--out", Path("thin.svg")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.info.at("thinning_iterations"), 2);
  ParsedSvg svg = ParseSvgText(Slurp(Path("thin.svg")));
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("raster"), 1u);
  EXPECT_EQ(svg.Count("skeleton-arcs"), 0u);
  EXPECT_EQ(svg.Count("path"), 0u);

  r = Render({"--map", world_, "--robot-radius", "1.5", "--from", "5,45", "--to", "95,5",
              "--planner", "skeleton", "--out", Path("radius.svg")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  svg = ParseSvgText(Slurp(Path("radius.svg")));
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("obstacle"), 3u);
  EXPECT_EQ(svg.Count("obstacle-original"), 3u);
  EXPECT_EQ(svg.Count("path"), 1u);
}

TEST_F(RenderCommandTest, FailedQueryIsANoteNotAnError) {
  Run r = Render({"--map", world_, "--from", "15,20", "--to", "95,5", "--out", Path("f.svg")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.info.at("paths").empty());
  ASSERT_FALSE(r.info.at("notes").empty());
  EXPECT_THAT(r.info["notes"][0].get<std::string>(), HasSubstr("START_OCCUPIED"));
  EXPECT_TRUE(ParseSvgText(Slurp(Path("f.svg"))).ok);
}

// A bad `dpnav render` call. Its arguments may name the fixture's files:
// "{world}", "{grid}", "{grid_scen}", "{out}" (the SVG that must not be
// written) and "{path:NAME}" (NAME in the fixture's directory).
struct BadRender {
  const char* what;
  std::vector<std::string> args;
  int exit_code;
  std::string message;
};

void PrintTo(const BadRender& c, std::ostream* os) { *os << c.what; }

class RenderCommandBadFlags : public RenderCommandTest,
                              public ::testing::WithParamInterface<BadRender> {
 protected:
  std::vector<std::string> Resolve(std::vector<std::string> args) const {
    for (std::string& a : args) {
      if (a == "{world}") {
        a = world_;
      } else if (a == "{grid}") {
        a = grid_;
      } else if (a == "{grid_scen}") {
        a = grid_scen_;
      } else if (a == "{out}") {
        a = Path("x.svg");
      } else if (a.rfind("{path:", 0) == 0) {
        a = Path(a.substr(6, a.size() - 7));
      }
    }
    return args;
  }
};

TEST_P(RenderCommandBadFlags, HaveTheirExitCodes) {
  const BadRender& c = GetParam();
  const std::vector<std::string> args = Resolve(c.args);
  Run r = Render(args);
  EXPECT_EQ(r.exit_code, c.exit_code) << absl::StrJoin(args, " ") << "\n" << r.err;
  EXPECT_THAT(r.err, HasSubstr(c.message)) << absl::StrJoin(args, " ");
  EXPECT_THAT(r.err, HasSubstr("dpnav render: error:")) << absl::StrJoin(args, " ");
  EXPECT_FALSE(fs::exists(Path("x.svg")));
}

INSTANTIATE_TEST_SUITE_P(
    Rows, RenderCommandBadFlags,
    ::testing::ValuesIn(std::vector<BadRender>{
        {"no out", {"--map", "{world}"}, 2, "--out"},
        {"no map", {"--out", "{out}"}, 2, "--map"},
        {"from without to", {"--map", "{world}", "--out", "{out}", "--from", "1,2"}, 2, "--to"},
        {"bad from",
         {"--map", "{world}", "--out", "{out}", "--from", "1,x", "--to", "2,2"},
         2,
         "--from"},
        {"points and a scenario",
         {"--map", "{world}", "--out", "{out}", "--from", "1,2", "--to", "2,2", "--scen",
          "{grid_scen}"},
         2,
         "either"},
        {"id without a scenario", {"--map", "{world}", "--out", "{out}", "--id", "1"}, 2, "--scen"},
        {"unknown planner",
         {"--map", "{world}", "--out", "{out}", "--planner", "astar", "--from", "1,2", "--to",
          "3,4"},
         2,
         "astar"},
        {"negative thinning",
         {"--map", "{world}", "--out", "{out}", "--thinning", "-3"},
         2,
         "--thinning"},
        {"size too small", {"--map", "{world}", "--out", "{out}", "--size", "5"}, 2, "--size"},
        {"iterations without a value",
         {"--map", "{world}", "--out", "{out}", "--iterations"},
         2,
         "--iterations"},
        {"unknown flag", {"--map", "{world}", "--out", "{out}", "--bogus"}, 2, "bogus"},
        {"missing map", {"--map", "{path:missing.json}", "--out", "{out}"}, 1, "missing.json"},
        {"unknown map extension", {"--map", "{path:notes.txt}", "--out", "{out}"}, 2, "notes.txt"},
        {"scenario id out of range",
         {"--map", "{grid}", "--scen", "{grid_scen}", "--id", "7", "--out", "{out}"},
         1,
         "--id 7"},
        {"output directory missing",
         {"--map", "{world}", "--out", "{path:no/such/dir/x.svg}"},
         1,
         "x.svg"},
    }),
    [](const ::testing::TestParamInfo<BadRender>& info) {
      return ::dpnav::testing::ParamTestName(info.param.what);
    });

TEST_F(RenderCommandTest, HelpListsTheFlags) {
  Run r = Render({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--iterations"));
  EXPECT_THAT(r.out, HasSubstr("--png"));
}

}  // namespace
}  // namespace dpnav
