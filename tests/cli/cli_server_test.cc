// The dpnav CLI's server commands as a user runs them (the real binary)
// against an in-process server: output formats and exit codes.
#include <algorithm>

#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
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

const std::string kWarehouse = SourcePath("examples/maps/warehouse.json");

class CliServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    options.auth_token = "tok";
    server_ = dpnav::testing::StartLoopbackServer(options);
    ASSERT_NE(server_, nullptr);
  }

  CommandResult Dpnav(std::vector<std::string> args) {
    args.insert(args.begin(), {CliBinary(), "--server", server_->address()});
    return RunCommand(args);
  }

  std::unique_ptr<server::Server> server_;
};

TEST_F(CliServerTest, HealthExitsZeroWhenServing) {
  auto r = Dpnav({"health"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "SERVING\n");
  // --server=ADDR works too.
  r = RunCommand({CliBinary(), "--server=" + server_->address(), "health"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Nobody listening: one error line, non-zero exit, within the deadline.
  server_->Shutdown();
  r = Dpnav({"--deadline-ms", "2000", "health"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST_F(CliServerTest, RegisterMapsPlan) {
  auto r = Dpnav({"--token", "tok", "register", kWarehouse});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string id(absl::StripTrailingAsciiWhitespace(r.out));
  ASSERT_EQ(CountLines(r.out), 1);
  auto client = Client::Create(dpnav::testing::TargetOptions(server_->address()));
  ASSERT_TRUE(client.ok());
  auto maps = (*client)->ListMaps();
  ASSERT_TRUE(maps.ok());
  ASSERT_EQ(maps->maps_size(), 1);
  EXPECT_EQ(maps->maps(0).map_id(), id);
  // The token may also follow the command, or come from $DPNAV_TOKEN.
  r = Dpnav({"register", kWarehouse, "--token", "tok"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(absl::StripTrailingAsciiWhitespace(r.out), id);
  // Without the token the server refuses: one line, exit 1.
  r = Dpnav({"register", kWarehouse});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("UNAUTHENTICATED"), std::string::npos) << r.err;

  r = Dpnav({"maps"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(CountLines(r.out), 1);
  EXPECT_EQ(r.out.rfind(id, 0), 0u) << r.out;
  EXPECT_NE(r.out.find("warehouse"), std::string::npos);
  r = Dpnav({"maps", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["map_id"], id);
  EXPECT_EQ(info["kind"], "rect_world");

  // --json: one object in the plan-batch line format.
  r = Dpnav({"plan", "--map", id, "--from", "500,500", "--to", "19500,11500", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(CountLines(r.out), 1);
  auto line = nlohmann::ordered_json::parse(r.out);
  std::vector<std::string> keys;
  for (const auto& [k, v] : line.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"id", "status", "length", "path", "time_us",
                                            "initial_length"}));
  EXPECT_EQ(line["id"], 0);
  EXPECT_EQ(line["status"], "OK");
  EXPECT_GE(line["length"].get<double>(), 22668.2655 * (1 - 1e-9));  // The scenario's optimum.
  EXPECT_EQ(line["path"].front(), nlohmann::json::array({500.0, 500.0}));
  EXPECT_EQ(line["path"].back(), nlohmann::json::array({19500.0, 11500.0}));
  // Text: a summary line, then one point per line.
  r = Dpnav(
      {"plan", "--map", id, "--from", "500,500", "--to", "19500,11500", "--planner", "skeleton"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> text = absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_GE(text.size(), 3u);
  EXPECT_EQ(text[0].rfind("# OK length", 0), 0u) << text[0];
  EXPECT_EQ(text[1], "500 500");
  EXPECT_EQ(text.back(), "19500 11500");

  // A planning failure is not OK: exit 1 (start outside the map).
  r = Dpnav({"plan", "--map", id, "--from", "-5,-5", "--to", "19500,11500", "--json"});
  EXPECT_EQ(r.exit_code, 1);
  line = nlohmann::json::parse(r.out);
  EXPECT_EQ(line["status"], "START_OUTSIDE_MAP");
  EXPECT_TRUE(line.contains("message"));
  r = Dpnav({"plan", "--map", id, "--from", "-5,-5", "--to", "19500,11500"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;

  r = Dpnav({"get", id});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["name"], "warehouse");
  r = Dpnav({"--token", "tok", "delete", id});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = Dpnav({"get", id});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("NOT_FOUND"), std::string::npos) << r.err;
}

struct ErrorCase {
  const char* what;
  std::vector<std::string> args;
  int exit_code;
};

void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.what; }

class CliServerErrors : public CliServerTest, public ::testing::WithParamInterface<ErrorCase> {};

TEST_P(CliServerErrors, AreOneLineWithTheirExitCode) {
  const ErrorCase& c = GetParam();
  auto r = Dpnav(c.args);
  EXPECT_EQ(r.exit_code, c.exit_code) << absl::StrJoin(c.args, " ") << ": " << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << absl::StrJoin(c.args, " ") << ": " << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Rows, CliServerErrors,
    ::testing::ValuesIn(std::vector<ErrorCase>{
        {"plan on an unknown map (NOT_FOUND)",
         {"plan", "--map", "nope", "--from", "1,1", "--to", "2,2"},
         1},
        {"one coordinate", {"plan", "--map", "x", "--from", "1", "--to", "2,2"}, 2},
        {"NaN coordinate", {"plan", "--map", "x", "--from", "nan,1", "--to", "2,2"}, 2},
        {"plan without a map", {"plan", "--from", "1,1", "--to", "2,2"}, 2},
        {"unknown planner",
         {"plan", "--map", "x", "--from", "1,1", "--to", "2,2", "--planner", "astar"},
         2},
        {"register without a file", {"register"}, 2},
        {"register a missing file", {"register", "/nonexistent/world.json", "--token", "tok"}, 1},
        {"register a file that is no map",
         {"register", SourcePath("examples/maps/README.md"), "--token", "tok"},
         1},
        {"unknown flag", {"maps", "--bogus"}, 2},
        {"unknown command", {"frobnicate"}, 2},
        {"no command", {}, 2},
        {"missing TLS CA file", {"--tls-ca", "/nonexistent/ca.pem", "maps"}, 1},
        {"zero deadline", {"--deadline-ms", "0", "maps"}, 2},
    }),
    [](const ::testing::TestParamInfo<ErrorCase>& info) {
      return ::dpnav::testing::ParamTestName(info.param.what);
    });

TEST_F(CliServerTest, HelpExitsZero) {
  auto r = Dpnav({"help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("register"), std::string::npos);
}

}  // namespace
}  // namespace dpnav
