// End-to-end tests of `dpnav plan-fleet`: runs the binary on a small MovingAI
// map written here, checks the JSON-lines contract and checks the timed
// paths it prints with the independent fleet checker.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "testing/fleet_checker.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;  // Keeps the keys in their printed order.

const std::string kBinary = dpnav::testing::BinaryPath("client/cli/dpnav");

// A corridor with a bay near its right end (file rows: y down).
constexpr char kMap[] =
    "type octile\nheight 4\nwidth 11\nmap\n"
    "@@@@@@@@@@@\n"
    "@.........@\n"
    "@@@@@@@.@@@\n"
    "@@@@@@@@@@@\n";
constexpr char kScen[] =
    "version 1\n"
    "0\tbay.map\t11\t4\t1\t1\t9\t1\t8\n"
    "0\tbay.map\t11\t4\t9\t1\t1\t1\t8\n";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct FleetRun {
  int exit_code = -1;
  std::vector<json> out;
  std::string err;
};

class PlanFleetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / absl::StrCat("dpnav_plan_fleet_test_", ::getpid());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "bay.map") << kMap;
    std::ofstream(dir_ / "bay.scen") << kScen;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  FleetRun Dpnav(const std::vector<std::string>& args) {
    std::vector<std::string> words = {kBinary, "plan-fleet"};
    for (const std::string& a : args) words.push_back("'" + a + "'");
    const std::string cmd = absl::StrCat(absl::StrJoin(words, " "), " > '", (dir_ / "out").string(),
                                         "' 2> '", (dir_ / "err").string(), "' < /dev/null");
    const int status = std::system(cmd.c_str());
    FleetRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    for (absl::string_view line : absl::StrSplit(Slurp(dir_ / "out"), '\n', absl::SkipEmpty())) {
      r.out.push_back(json::parse(line));
    }
    r.err = Slurp(dir_ / "err");
    return r;
  }

  std::string Map() const { return (dir_ / "bay.map").string(); }
  std::string Scen() const { return (dir_ / "bay.scen").string(); }

  fs::path dir_;
};

std::vector<std::string> Keys(const json& j) {
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  return keys;
}

TEST_F(PlanFleetCli, SwapInACorridorPrintsValidTimedPaths) {
  const FleetRun r = Dpnav(
      {"--map", Map(), "--scen", Scen(), "--agents", "2", "--radius", "0.35", "--time-limit", "5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.out.size(), 3u);
  std::vector<testing::CheckedRobot> robots = {{{1.5, 1.5}, {9.5, 1.5}, 0.35, 1},
                                               {{9.5, 1.5}, {1.5, 1.5}, 0.35, 1}};
  std::vector<TimedPath> paths;
  double sum = 0, makespan = 0;
  for (int k = 0; k < 2; ++k) {
    const json& line = r.out[k];
    EXPECT_EQ(Keys(line), (std::vector<std::string>{"id", "status", "path", "arrival"}));
    EXPECT_EQ(line.at("id"), k);
    ASSERT_EQ(line.at("status"), "OK");
    TimedPath p;
    for (const json& q : line.at("path")) {
      ASSERT_EQ(q.size(), 3u);
      p.push_back({Vec2(q[0].get<double>(), q[1].get<double>()), q[2].get<double>()});
    }
    ASSERT_FALSE(p.empty());
    EXPECT_EQ(line.at("arrival").get<double>(), p.back().t);
    sum += p.back().t;
    makespan = std::max(makespan, p.back().t);
    paths.push_back(p);
  }
  const absl::Status valid = testing::CheckFleet(
      OccupancyGrid{"bay", 11, 4, 1.0, {0, 0}, {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0,
                                                0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 0,
                                                1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}},
      robots, paths);
  EXPECT_TRUE(valid.ok()) << valid;
  const json& s = r.out[2];
  EXPECT_EQ(Keys(s), (std::vector<std::string>{"agents", "solved", "sum_of_costs", "makespan",
                                               "time_ms", "lower_bound"}));
  EXPECT_EQ(s.at("agents"), 2);
  EXPECT_EQ(s.at("solved"), 2);
  EXPECT_NEAR(s.at("sum_of_costs").get<double>(), sum, 1e-9);
  EXPECT_NEAR(s.at("makespan").get<double>(), makespan, 1e-9);
  // Alone, each would go 8 straight along the corridor.
  EXPECT_NEAR(s.at("lower_bound").get<double>(), 16, 1e-9);
  EXPECT_GT(sum, 16);
  const json info = json::parse(r.err);
  EXPECT_EQ(info.at("all_solved"), true);
  EXPECT_GE(info.at("first_solution_ms").get<double>(), 0);
}

TEST_F(PlanFleetCli, BadFlagsAndTooFewLines) {
  EXPECT_EQ(Dpnav({"--map", Map(), "--scen", Scen()}).exit_code, 2);  // No --agents.
  EXPECT_EQ(Dpnav({"--map", Map(), "--scen", Scen(), "--agents", "0"}).exit_code, 2);
  EXPECT_EQ(Dpnav({"--map", Map(), "--scen", Scen(), "--agents", "2", "--speed", "0"}).exit_code,
            2);
  EXPECT_EQ(
      Dpnav({"--map", Map(), "--scen", Scen(), "--agents", "2", "--time-limit", "-1"}).exit_code,
      2);
  const FleetRun few = Dpnav({"--map", Map(), "--scen", Scen(), "--agents", "3"});
  EXPECT_EQ(few.exit_code, 1);
  EXPECT_NE(few.err.find("fewer than --agents"), std::string::npos) << few.err;
}

}  // namespace
}  // namespace dpnav
