// dpnav-loadtest run --update-every-ms against a server on loopback: every
// UpdateMap answered, as many as the run's span allows, the plans named the
// latest version and were answered OK, the server holds one version per
// block, and bad flag values are usage errors.
//
// The update count is bounded from the reported span (never asserted against
// wall time): update k starts at (k + 1) T after the start or when update
// k - 1 ends, whichever is later, so the count is at most span / T and at
// least span / (T + the slowest update), minus one for the edges.
#include <cmath>
#include <fstream>
#include <set>

#include "absl/strings/str_join.h"
#include "dpnav/client.h"
#include "dpnav/v1/record.pb.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/client/client_test_util.h"
#include "tests/client/replay_records.h"

namespace dpnav {
namespace {

using dpnav::testing::LoadtestBinary;
using dpnav::testing::ReadRecords;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;

const std::string kWarehouse = SourcePath("examples/maps/warehouse.json");

int64_t Sum(const nlohmann::json& counts) {
  int64_t s = 0;
  for (const auto& [k, v] : counts.items()) s += v.get<int64_t>();
  return s;
}

double DistanceToBox(const v1::Point& p, const nlohmann::json& box) {
  const double dx =
      std::max({box["min_x"].get<double>() - p.x(), 0.0, p.x() - box["max_x"].get<double>()});
  const double dy =
      std::max({box["min_y"].get<double>() - p.y(), 0.0, p.y() - box["max_y"].get<double>()});
  return std::hypot(dx, dy);
}

class LoadtestUpdatesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = dpnav::testing::StartLoopbackServer();
    ASSERT_NE(server_, nullptr);
    target_ = server_->address();
    replay_ = dir_.File("w.replay");
    auto r = RunCommand({LoadtestBinary(), "synth", "--map", kWarehouse, "--requests", "200",
                         "--seed", "11", "--out", replay_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  dpnav::testing::CommandResult Run(std::vector<std::string> flags) {
    std::vector<std::string> argv = {LoadtestBinary(), "run",   "--target", target_,
                                     "--replay",       replay_, "--quiet"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    return RunCommand(argv, std::chrono::seconds(120));
  }

  TempDir dir_;
  std::unique_ptr<server::Server> server_;
  std::string target_;
  std::string replay_;
};

TEST_F(LoadtestUpdatesTest, UpdatesDuringARun) {
  const std::string json = dir_.File("report.json");
  constexpr double kEveryMs = 200;
  auto r = Run({"--rate", "50", "--duration", "2", "--update-every-ms", "200", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("update ms"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(ReadWholeFile(json));
  const nlohmann::json& u = j["updates"];
  ASSERT_TRUE(u.is_object()) << j.dump();

  // Every UpdateMap answered OK, as many as the span allows.
  const int64_t count = u["count"].get<int64_t>();
  EXPECT_EQ(u["ok"], count);
  EXPECT_TRUE(u["errors"].empty()) << u["errors"];
  const double span_ms = u["span_s"].get<double>() * 1000;
  const double slowest_ms = u["latency_us"]["max"].get<double>() / 1000;
  EXPECT_LE(count, static_cast<int64_t>(std::floor(span_ms / kEveryMs)) + 1) << u.dump();
  EXPECT_GE(count, std::max<int64_t>(
                       1, static_cast<int64_t>(std::floor(span_ms / (kEveryMs + slowest_ms))) - 1))
      << u.dump();
  // Blocks (even updates) make a version; each clear removes the box just
  // blocked, which gives back the base map (already registered).
  EXPECT_EQ(u["new_versions"], (count + 1) / 2);
  EXPECT_EQ(u["already_registered"], count / 2);

  // Every plan answered OK: OK or NO_PATH (the box may close a corridor;
  // it is never on a start or goal).
  const int64_t plans = j["requests"].get<int64_t>();
  EXPECT_GT(plans, 0);
  EXPECT_EQ(j["ok"], plans);
  for (const auto& [outcome, n] : j["outcomes"].items()) {
    EXPECT_TRUE(outcome == "OK" || outcome == "NO_PATH") << outcome;
  }
  EXPECT_EQ(Sum(u["plans_during_update"]) + Sum(u["plans_outside_update"]), plans);
  EXPECT_EQ(u["plan_latency_during_update_us"]["count"], Sum(u["plans_during_update"]));
  EXPECT_EQ(u["plan_latency_outside_update_us"]["count"], Sum(u["plans_outside_update"]));
  EXPECT_EQ(u["latency_us"]["count"], count);
  EXPECT_EQ(u["plans_on_version"].get<int64_t>() + u["plans_on_base"].get<int64_t>(), plans);

  // The box keeps a quarter side away from every start and goal.
  const nlohmann::json& box = u["box"];
  const double side = box["max_x"].get<double>() - box["min_x"].get<double>();
  auto records = ReadRecords(replay_);
  for (size_t i = 1; i < records.size(); ++i) {
    EXPECT_GE(DistanceToBox(records[i].plan_path().start(), box), side / 4);
    EXPECT_GE(DistanceToBox(records[i].plan_path().goal(), box), side / 4);
  }

  // The server holds one version per block, each made from the base map.
  auto client = Client::Create(dpnav::testing::TargetOptions(target_));
  ASSERT_TRUE(client.ok());
  auto maps = (*client)->ListMaps();
  ASSERT_TRUE(maps.ok()) << maps.status();
  const std::string base = u["base_id"];
  std::set<std::string> versions;
  for (const v1::MapInfo& info : maps->maps()) {
    if (info.map_id() == base) continue;
    EXPECT_EQ(info.base_id(), base);
    EXPECT_EQ(info.parent_id(), base);
    EXPECT_EQ(info.version(), 1u);
    EXPECT_EQ(info.blocked_size(), 1);
    versions.insert(info.map_id());
  }
  EXPECT_EQ(static_cast<int64_t>(versions.size()), u["new_versions"].get<int64_t>());
  const std::string last = u["last_id"];
  EXPECT_TRUE(last == base || versions.count(last) == 1) << last;
}

TEST_F(LoadtestUpdatesTest, GivenBoxIsUsed) {
  const std::string json = dir_.File("box.json");
  auto r = Run({"--rate", "20", "--requests", "10", "--update-every-ms", "100", "--update-box",
                "100,100,300,250", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json u = nlohmann::json::parse(ReadWholeFile(json))["updates"];
  EXPECT_EQ(u["box"]["min_x"], 100);
  EXPECT_EQ(u["box"]["min_y"], 100);
  EXPECT_EQ(u["box"]["max_x"], 300);
  EXPECT_EQ(u["box"]["max_y"], 250);
  EXPECT_EQ(u["ok"], u["count"]);
}

TEST_F(LoadtestUpdatesTest, BadFlagValuesAreUsageErrors) {
  const std::vector<std::vector<std::string>> bad = {
      {"--update-every-ms", "0"},
      {"--update-every-ms", "-5"},
      {"--update-every-ms", "often"},
      {"--update-every-ms", "100", "--update-box", "1,2,3"},
      {"--update-every-ms", "100", "--update-box", "5,5,1,1"},
      {"--update-every-ms", "100", "--update-box", "1,2,nan,4"},
      {"--update-every-ms", "100", "--update-box", "a,b,c,d"},
      {"--update-every-ms", "100", "--update-box", "-900,-900,-500,-500"},
      {"--update-every-ms", "100", "--update-box", "30000,100,31000,200"},
      {"--update-box", "1,1,2,2"},
      {"--update-every-ms", "100", "--empty"},
  };
  for (const auto& flags : bad) {
    std::vector<std::string> args = {"--requests", "5"};
    args.insert(args.end(), flags.begin(), flags.end());
    auto r = Run(args);
    const std::string what = absl::StrJoin(flags, " ");
    EXPECT_EQ(r.exit_code, 2) << what << ": " << r.err;
    int error_lines = 0;
    for (size_t at = r.err.find(": error: "); at != std::string::npos;
         at = r.err.find(": error: ", at + 1)) {
      ++error_lines;
    }
    EXPECT_EQ(error_lines, 1) << what << ": " << r.err;
    EXPECT_NE(r.err.find("--update-"), std::string::npos) << what << ": " << r.err;
    EXPECT_EQ(r.out.find("requests"), std::string::npos) << what << ": " << r.out;
  }
}

}  // namespace
}  // namespace dpnav
