// The dpnav CLI's live-map commands as a user runs them (the real binary)
// against an in-process server: update prints the version's id (checked
// against GetMap), watch prints one JSON line per event, validate says which
// path a change broke; bad boxes are usage errors.
#include <atomic>
#include <fstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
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
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;

class CliLiveMapsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = dpnav::testing::StartLoopbackServer(server::ServerOptions());
    ASSERT_NE(server_, nullptr);
    auto client = Client::Create(dpnav::testing::TargetOptions(server_->address()));
    ASSERT_TRUE(client.ok());
    client_ = *std::move(client);
    v1::Map map;
    v1::RectWorld* w = map.mutable_rect_world();
    w->set_width(100);
    w->set_height(100);
    v1::Rectangle* r = w->add_obstacles();
    r->set_min_x(40);
    r->set_min_y(20);
    r->set_max_x(60);
    r->set_max_y(80);
    auto reg = client_->RegisterMap(map);
    ASSERT_TRUE(reg.ok()) << reg.status();
    base_ = reg->map_id();
  }

  CommandResult Dpnav(std::vector<std::string> args) {
    args.insert(args.begin(), {CliBinary(), "--server", server_->address()});
    return RunCommand(args);
  }

  std::unique_ptr<server::Server> server_;
  std::unique_ptr<Client> client_;
  std::string base_;
};

TEST_F(CliLiveMapsTest, UpdatePrintsTheVersionAndValidateFindsTheBrokenPath) {
  auto r = Dpnav({"update", "--map", base_, "--block", "40,0,60,20", "--block", "0,90,10,100"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string version(absl::StripTrailingAsciiWhitespace(r.out));
  auto info = client_->GetMap(version);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->info().parent_id(), base_);
  EXPECT_EQ(info->info().blocked_size(), 2);
  // A path under the wall: valid on the base, broken on the version.
  const std::string path_file = absl::StrCat(::testing::TempDir(), "/cli_live_path.txt");
  std::ofstream(path_file) << "# under the wall\n10,10\n90 10\n";
  r = Dpnav({"validate", "--map", base_, "--path", path_file});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["valid"].get<bool>());
  r = Dpnav({"validate", "--map", version, "--path", path_file});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_EQ(j["first_invalid_element"], "segment");
  EXPECT_EQ(j["first_invalid_index"], 0);
}

TEST_F(CliLiveMapsTest, BadBoxesAreUsageErrors) {
  for (const std::string bad : {"1,2,3", "3,0,1,1", "nan,0,1,1", "a,b,c,d"}) {
    auto r = Dpnav({"update", "--map", base_, "--block", bad});
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
  }
  EXPECT_EQ(Dpnav({"update", "--map", base_}).exit_code, 2);
  // Outside the map: the server's INVALID_ARGUMENT, exit 1.
  auto r = Dpnav({"update", "--map", base_, "--clear", "200,200,300,300"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("does not meet the map"), std::string::npos) << r.err;
}

TEST_F(CliLiveMapsTest, WatchPrintsOneJsonLinePerEvent) {
  CommandResult watch;
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    watch = Dpnav({"watch", "--map", base_, "--count", "1", "--for-ms", "20000"});
    done.store(true);
  });
  // The watch may not be in place yet: update until it has seen a version
  // (each update a new box, so a new version), at most 100 times.
  auto live = LiveMapClient::Create(dpnav::testing::TargetOptions(server_->address()));
  ASSERT_TRUE(live.ok());
  std::vector<std::string> made;
  for (int k = 0; k < 100 && !done.load(); ++k) {
    v1::UpdateMapRequest req;
    req.set_map_id(base_);
    v1::Rectangle* b = req.add_block();
    b->set_min_x(k * 0.1);
    b->set_min_y(0);
    b->set_max_x(k * 0.1 + 0.05);
    b->set_max_y(1);
    auto up = (*live)->UpdateMap(req);
    ASSERT_TRUE(up.ok()) << up.status();
    made.push_back(up->map_id());
  }
  watcher.join();
  ASSERT_EQ(watch.exit_code, 0) << watch.err;
  std::vector<std::string> lines =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(watch.out), '\n');
  ASSERT_EQ(lines.size(), 2u) << watch.out;
  const auto first = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(first["kind"], "watching");
  const auto second = nlohmann::json::parse(lines[1]);
  EXPECT_EQ(second["kind"], "new_version");
  EXPECT_EQ(second["parent_id"], base_);
  EXPECT_EQ(second["version"], 1);
  EXPECT_NE(std::find(made.begin(), made.end(), second["map_id"].get<std::string>()), made.end());
}

// Whether the segment a-b enters the open box (x0, x1) x (y0, y1): the
// parametric clip of the segment against the box, written apart from core.
bool EntersOpenBox(double ax, double ay, double bx, double by, double x0, double y0, double x1,
                   double y1) {
  double t0 = 0, t1 = 1;
  const double d[2] = {bx - ax, by - ay};
  const double lo[2] = {x0 - ax, y0 - ay}, hi[2] = {x1 - ax, y1 - ay};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (lo[k] >= 0 || hi[k] <= 0) return false;  // On or outside a side.
      continue;
    }
    double a = lo[k] / d[k], b = hi[k] / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t1 - t0 > 1e-12;
}

// plan-batch --block prepares the map, applies the block as an update and
// plans on the edited map: the query whose straight run crossed the box now
// goes around it; --full plans the same lengths; the summary has update_ms.
TEST(CliPlanBatchUpdateTest, BlockedBoxIsAvoided) {
  const std::string map = SourcePath("examples/maps/warehouse.json");
  const std::string scen = SourcePath("examples/maps/warehouse.scen");
  const std::vector<std::string> block = {"--block", "7000,2500,7400,3500"};
  auto run = [&](bool full) {
    std::vector<std::string> args = {CliBinary(), "plan-batch", "--map",   map,
                                     "--scen",    scen,         "--limit", "8"};
    args.insert(args.end(), block.begin(), block.end());
    if (full) args.push_back("--full");
    return RunCommand(args);
  };
  const CommandResult plain =
      RunCommand({CliBinary(), "plan-batch", "--map", map, "--scen", scen, "--limit", "8"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const CommandResult edited = run(false);
  ASSERT_EQ(edited.exit_code, 0) << edited.err;
  const CommandResult full = run(true);
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const auto summary = nlohmann::json::parse(edited.err.substr(0, edited.err.find('\n')));
  EXPECT_GT(summary["update_ms"].get<double>(), 0);
  EXPECT_GT(summary["prepare_ms"].get<double>(), 0);
  std::vector<std::string> before =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(plain.out), '\n');
  std::vector<std::string> after =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(edited.out), '\n');
  std::vector<std::string> baseline =
      absl::StrSplit(absl::StripTrailingAsciiWhitespace(full.out), '\n');
  ASSERT_EQ(before.size(), after.size());
  ASSERT_EQ(after.size(), baseline.size());
  int crossed_before = 0;
  for (size_t k = 0; k < after.size(); ++k) {
    const auto b = nlohmann::json::parse(before[k]);
    const auto a = nlohmann::json::parse(after[k]);
    const auto f = nlohmann::json::parse(baseline[k]);
    ASSERT_EQ(a["status"], "OK") << after[k];
    EXPECT_NEAR(a["length"].get<double>(), f["length"].get<double>(), 1e-6) << k;
    auto crosses = [](const nlohmann::json& line) {
      const auto& p = line["path"];
      for (size_t i = 0; i + 1 < p.size(); ++i) {
        if (EntersOpenBox(p[i][0], p[i][1], p[i + 1][0], p[i + 1][1], 7000, 2500, 7400, 3500)) {
          return true;
        }
      }
      return false;
    };
    crossed_before += crosses(b) ? 1 : 0;
    EXPECT_FALSE(crosses(a)) << after[k];
    if (crosses(b)) {
      EXPECT_GT(a["length"].get<double>(), b["length"].get<double>());
    }
  }
  EXPECT_GE(crossed_before, 1);  // The box does stand in some path's way.
}

}  // namespace
}  // namespace dpnav
