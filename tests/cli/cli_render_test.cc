// `dpnav --server ADDR render` as a user runs it (the real binary) against an
// in-process server on loopback: the file it writes parses (SVG) or is a PNG,
// its JSON line names the paths, and errors are one line with their exit code.
#include <algorithm>
#include <cstdlib>

#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/cli/cli_loopback_fixture.h"
#include "tests/client/client_test_util.h"
#include "tests/testing/param_name.h"
#include "tests/testing/svg_check.h"

namespace dpnav {
namespace {

using dpnav::testing::CliBinary;
using dpnav::testing::CommandResult;
using dpnav::testing::CountLines;
using dpnav::testing::ParsedSvg;
using dpnav::testing::ParseSvgText;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;

class CliRenderTest : public dpnav::testing::CliLoopbackTest {};

TEST_F(CliRenderTest, WritesAnSvgThatParses) {
  const std::string out = dir_.File("w.svg");
  auto r = Dpnav({"render", "--map-id", id_, "--from", "500,500", "--to", "19500,11500",
                  "--planner", "dp_plus", "--units", "mm", "--size", "600", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(CountLines(r.out), 1) << r.out;
  const auto info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["content_type"], "image/svg+xml");
  ASSERT_EQ(info["paths"].size(), 2u) << r.out;
  EXPECT_EQ(info["paths"][0]["label"], "skeleton (initial)");
  EXPECT_EQ(info["paths"][1]["label"], "dp_plus");
  EXPECT_EQ(info["paths"][1]["status"], "OK");
  // The warehouse scenario's optimum for this query.
  EXPECT_GE(info["paths"][1]["length"].get<double>(), 22668.2655 * (1 - 1e-9));

  const std::string text = ReadWholeFile(out);
  EXPECT_EQ(info["bytes"].get<size_t>(), text.size());
  const ParsedSvg svg = ParseSvgText(text);
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.root, "svg");
  EXPECT_GT(svg.Count("obstacle"), 0u);
  EXPECT_EQ(svg.Count("skeleton-arcs"), 1u);
  EXPECT_EQ(svg.Count("path"), 2u);
  EXPECT_EQ(svg.Count("start"), 1u);
  EXPECT_EQ(svg.Count("goal"), 1u);
  EXPECT_EQ(svg.Count("legend"), 1u);
  EXPECT_NE(svg.text.find("warehouse"), std::string::npos);

  // --map works as well as --map-id, and --iterations draws the DP steps.
  r = Dpnav({"render", "--map", id_, "--from", "500,500", "--to", "19500,11500", "--planner", "dp",
             "--iterations", "--no-skeleton", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto again = nlohmann::json::parse(r.out);
  const ParsedSvg svg2 = ParseSvgText(ReadWholeFile(out));
  ASSERT_TRUE(svg2.ok) << svg2.error;
  EXPECT_EQ(svg2.Count("skeleton-arcs"), 0u);
  EXPECT_EQ(svg2.Count("iteration"),
            again.value("iteration_lengths", nlohmann::json::array()).size());
}

TEST_F(CliRenderTest, WritesAPng) {
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "rsvg-convert (librsvg2-bin) is not installed";
  }
  const std::string out = dir_.File("w.png");
  auto r = Dpnav({"render", "--map-id", id_, "--from", "500,500", "--to", "19500,11500", "--size",
                  "300", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string png = ReadWholeFile(out);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

// A bad `dpnav render` call. Its arguments may name "{id}" (the registered
// map), "{out}" (an SVG in the fixture's directory) and "{file:NAME}" (NAME
// there).
struct RenderError {
  const char* what;
  std::vector<std::string> args;
  int exit_code;
};

void PrintTo(const RenderError& c, std::ostream* os) { *os << c.what; }

class CliRenderErrors : public CliRenderTest, public ::testing::WithParamInterface<RenderError> {
 protected:
  std::vector<std::string> Resolve(std::vector<std::string> args) const {
    for (std::string& a : args) {
      if (a == "{id}") {
        a = id_;
      } else if (a == "{out}") {
        a = dir_.File("x.svg");
      } else if (a.rfind("{file:", 0) == 0) {
        a = dir_.File(a.substr(6, a.size() - 7));
      }
    }
    return args;
  }
};

TEST_P(CliRenderErrors, AreOneLineWithTheirExitCode) {
  const RenderError& c = GetParam();
  const std::vector<std::string> args = Resolve(c.args);
  auto r = Dpnav(args);
  EXPECT_EQ(r.exit_code, c.exit_code) << absl::StrJoin(args, " ") << ": " << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << absl::StrJoin(args, " ") << ": " << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Rows, CliRenderErrors,
    ::testing::ValuesIn(std::vector<RenderError>{
        {"unknown map (NOT_FOUND)",
         {"render", "--map-id", "m_0123456789abcdef0123456789abcdef", "--from", "1,1", "--to",
          "2,2", "--out", "{out}"},
         1},
        {"size too small (INVALID_ARGUMENT from the server)",
         {"render", "--map-id", "{id}", "--from", "1,1", "--to", "2,2", "--size", "5", "--out",
          "{out}"},
         1},
        {"unknown output format",
         {"render", "--map-id", "{id}", "--from", "1,1", "--to", "2,2", "--out", "{file:x.gif}"},
         2},
        {"no out", {"render", "--map-id", "{id}", "--from", "1,1", "--to", "2,2"}, 2},
        {"no map id", {"render", "--from", "1,1", "--to", "2,2", "--out", "{out}"}, 2},
        {"one coordinate",
         {"render", "--map-id", "{id}", "--from", "1", "--to", "2,2", "--out", "{out}"},
         2},
        {"unknown planner",
         {"render", "--map-id", "{id}", "--from", "1,1", "--to", "2,2", "--planner", "astar",
          "--out", "{out}"},
         2},
        {"output directory missing",
         {"render", "--map-id", "{id}", "--from", "1,1", "--to", "2,2", "--out",
          "/nonexistent/dir/x.svg"},
         1},
    }),
    [](const ::testing::TestParamInfo<RenderError>& info) {
      return ::dpnav::testing::ParamTestName(info.param.what);
    });

// The server's code is named in the message.
TEST_F(CliRenderTest, ErrorNamesTheServersCode) {
  auto r = Dpnav({"render", "--map-id", "m_0123456789abcdef0123456789abcdef", "--from", "1,1",
                  "--to", "2,2", "--out", dir_.File("x.svg")});
  EXPECT_NE(r.err.find("NOT_FOUND"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace dpnav
