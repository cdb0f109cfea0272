// A planner that cannot run on a map, over gRPC: the visibility planner on a
// grid whose visibility graph is over its node limit. PlanPath answers
// FAILED_PRECONDITION (the status table), a PlanPaths item
// OUTCOME_PLANNER_UNAVAILABLE in its outcome, and the same map still serves
// the other planners.
#include <string>

#include "core/planning/visibility_graph.h"
#include "gtest/gtest.h"
#include "server/status_mapping.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

// 200 x 200 cells with an isolated blocked cell at every odd (i, j): four
// convex corners each, 40000 graph nodes in all.
constexpr int kSide = 200;
v1::Map DottedGrid() {
  v1::Map m;
  m.set_name("dotted");
  v1::OccupancyGrid* g = m.mutable_grid();
  g->set_width(kSide);
  g->set_height(kSide);
  g->set_resolution(1.0);
  std::string cells(static_cast<size_t>(kSide) * kSide, '\0');
  for (int j = 1; j < kSide; j += 2) {
    for (int i = 1; i < kSide; i += 2) cells[static_cast<size_t>(j) * kSide + i] = 1;
  }
  g->set_cells(cells);
  return m;
}

TEST(PlannerUnavailable, StatusTableRow) {
  EXPECT_EQ(ToProtoOutcome(PlanOutcome::kPlannerUnavailable), v1::OUTCOME_PLANNER_UNAVAILABLE);
  EXPECT_EQ(ProtoOutcomeName(v1::OUTCOME_PLANNER_UNAVAILABLE),
            PlanOutcomeName(PlanOutcome::kPlannerUnavailable));
  EXPECT_TRUE(OutcomeIsRpcError(PlanOutcome::kPlannerUnavailable));
  const grpc::Status s = OutcomeRpcStatus(PlanOutcome::kPlannerUnavailable, "too big");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(s.error_message(), "too big");
}

TEST(PlannerUnavailable, OverTheGraphLimitOverGrpc) {
  ASSERT_GT(size_t{4} * (kSide / 2) * (kSide / 2), VisibilityGraph::kMaxNodes);
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, DottedGrid());
  const v1::Point start = P(0.5, 0.5), goal = P(198.5, 198.5);

  for (int attempt = 0; attempt < 2; ++attempt) {  // The second is told at once.
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub->PlanPath(ctx.get(), PlanRequest(id, start, goal), &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << s.error_message();
    EXPECT_NE(s.error_message().find("visibility"), std::string::npos) << s.error_message();
  }

  v1::PlanPathsRequest batch;
  batch.set_map_id(id);
  batch.mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
  *batch.add_queries()->mutable_start() = start;
  *batch.mutable_queries(0)->mutable_goal() = goal;
  v1::PlanPathsResponse results;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPaths(ctx.get(), batch, &results);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(results.results_size(), 1);
  EXPECT_EQ(results.results(0).outcome(), v1::OUTCOME_PLANNER_UNAVAILABLE);
  EXPECT_FALSE(results.results(0).message().empty());
  EXPECT_EQ(results.results(0).path_size(), 0);

  for (v1::Planner planner : {v1::PLANNER_SKELETON, v1::PLANNER_DP_PLUS}) {
    v1::PlanPathResponse resp;
    auto c = Ctx();
    const grpc::Status ok = stub->PlanPath(c.get(), PlanRequest(id, start, goal, planner), &resp);
    ASSERT_TRUE(ok.ok()) << ok.error_message();
    EXPECT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  }
}

}  // namespace
}  // namespace dpnav::server
