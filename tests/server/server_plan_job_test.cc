// The plan job behind PlanPath and PlanPaths (planner_service.cc RunPlanJob),
// with messages larger than the first block of the per-call protobuf arena
// (4 KiB): a batch of hundreds of queries answers like the single calls, and
// a path of more than a hundred points comes back whole and free.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/server_test_util.h"

namespace dpnav::server::testing {
namespace {

class ServerPlanJobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer(TestOptions());
    stub_ = Stub(server_->address());
  }
  void TearDown() override { server_->Shutdown(); }

  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
};

v1::PlanPathRequest Single(const std::string& id, const v1::Point& s, const v1::Point& g,
                           v1::Planner planner) {
  v1::PlanPathRequest req;
  req.set_map_id(id);
  *req.mutable_start() = s;
  *req.mutable_goal() = g;
  req.mutable_options()->set_planner(planner);
  return req;
}

TEST_F(ServerPlanJobTest, LargeBatchAnswersLikeSingleCalls) {
  const std::string id = MustRegister(*stub_, RandomRectWorld(80, 7));  // 13000 x 10000.
  v1::PlanPathsRequest req;
  req.set_map_id(id);
  req.mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(1, 12999), y(1, 9999);
  constexpr int kQueries = 300;  // Request and reply both well over 4 KiB.
  for (int k = 0; k < kQueries; ++k) {
    v1::PlanQuery* q = req.add_queries();
    *q->mutable_start() = P(x(rng), y(rng));
    *q->mutable_goal() = P(x(rng), y(rng));
  }
  ASSERT_GT(req.ByteSizeLong(), 4096u);
  v1::PlanPathsResponse batch;
  auto ctx = Ctx();
  const grpc::Status s = stub_->PlanPaths(ctx.get(), req, &batch);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(batch.results_size(), kQueries);
  int ok = 0, occupied = 0;
  for (int k = 0; k < kQueries; ++k) {
    const v1::PlanPathResponse& r = batch.results(k);
    ok += r.outcome() == v1::OUTCOME_OK;
    occupied +=
        r.outcome() == v1::OUTCOME_START_OCCUPIED || r.outcome() == v1::OUTCOME_GOAL_OCCUPIED;
    if (r.outcome() == v1::OUTCOME_OK) {
      ASSERT_GE(r.path_size(), 2);
      EXPECT_EQ(r.path(0).x(), req.queries(k).start().x());
      EXPECT_EQ(r.path(0).y(), req.queries(k).start().y());
    }
  }
  // Random points land both in free space and in obstacles.
  EXPECT_GT(ok, 0);
  EXPECT_GT(occupied, 0);
  for (int k = 0; k < kQueries; k += 15) {
    v1::PlanPathResponse single;
    auto c = Ctx();
    ASSERT_TRUE(stub_
                    ->PlanPath(c.get(),
                               Single(id, req.queries(k).start(), req.queries(k).goal(),
                                      v1::PLANNER_VISIBILITY),
                               &single)
                    .ok());
    EXPECT_EQ(single.outcome(), batch.results(k).outcome()) << k;
    EXPECT_DOUBLE_EQ(single.length(), batch.results(k).length()) << k;
    ASSERT_EQ(single.path_size(), batch.results(k).path_size()) << k;
    for (int i = 0; i < single.path_size(); ++i) {
      EXPECT_EQ(single.path(i).x(), batch.results(k).path(i).x());
      EXPECT_EQ(single.path(i).y(), batch.results(k).path(i).y());
    }
  }
}

// A serpentine grid: a wall on every other row, its gap alternating between
// the left and the right end, so the shortest path turns at every wall.
v1::Map Serpentine(int width, int height) {
  v1::Map m;
  m.set_name("serpentine");
  v1::OccupancyGrid* g = m.mutable_grid();
  g->set_width(width);
  g->set_height(height);
  g->set_resolution(1.0);
  std::string cells;
  for (int j = 0; j < height; ++j) {
    const bool wall = j % 2 == 1 && j < height - 1;
    const bool gap_left = (j / 2) % 2 == 0;
    for (int i = 0; i < width; ++i) {
      const bool gap = gap_left ? i < 2 : i >= width - 2;
      cells.push_back(wall && !gap ? 1 : 0);
    }
  }
  g->set_cells(cells);
  return m;
}

TEST_F(ServerPlanJobTest, LongPathComesBackWholeAndFree) {
  constexpr int kW = 40, kH = 241;  // 120 walls.
  const std::string id = MustRegister(*stub_, Serpentine(kW, kH));
  const v1::Point start = P(20.5, 0.5), goal = P(20.5, kH - 0.5);
  v1::PlanPathResponse resp;
  auto ctx = Ctx(absl::Seconds(40));
  const grpc::Status s =
      stub_->PlanPath(ctx.get(), Single(id, start, goal, v1::PLANNER_DP_PLUS), &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  // At least one turn per wall: far more points than the arena's first block holds.
  EXPECT_GE(resp.path_size(), 120);
  EXPECT_GT(resp.ByteSizeLong(), 2000u);
  EXPECT_EQ(resp.path(0).x(), start.x());
  EXPECT_EQ(resp.path(0).y(), start.y());
  EXPECT_EQ(resp.path(resp.path_size() - 1).x(), resp.goal_used().x());
  EXPECT_EQ(resp.path(resp.path_size() - 1).y(), resp.goal_used().y());
  double length = 0;
  for (int i = 1; i < resp.path_size(); ++i) {
    length += std::hypot(resp.path(i).x() - resp.path(i - 1).x(),
                         resp.path(i).y() - resp.path(i - 1).y());
  }
  EXPECT_NEAR(resp.length(), length, 1e-6 * length);
  // The server's own collision check agrees that the path is free.
  v1::ValidatePathRequest check;
  check.set_map_id(id);
  *check.mutable_path() = resp.path();
  v1::ValidatePathResponse valid;
  auto c2 = Ctx();
  ASSERT_TRUE(stub_->ValidatePath(c2.get(), check, &valid).ok());
  EXPECT_TRUE(valid.valid()) << valid.message();
}

}  // namespace
}  // namespace dpnav::server::testing
