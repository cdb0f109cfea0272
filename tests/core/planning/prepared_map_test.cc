// PreparedMap's lazily built visibility graph and the outcomes Plan() gives
// when that graph cannot be had: PLANNER_UNAVAILABLE for a map over the
// graph's limits (every later query too, at once), and DEADLINE_EXCEEDED /
// CANCELLED for a build the caller's StopCondition stops, which leaves
// nothing behind: the next query builds the graph and plans normally.
#include "core/planning/prepared_map.h"

#include <cstdint>
#include <memory>

#include "absl/time/clock.h"
#include "core/planning/plan_types.h"
#include "core/planning/planner.h"
#include "core/planning/visibility_graph.h"
#include "gtest/gtest.h"

namespace dpnav {
namespace {

// A width x width grid with one blocked cell at every (k*step+1, l*step+1):
// isolated cells, each with four convex corners (the graph's nodes).
OccupancyGrid DottedGrid(int width, int step) {
  OccupancyGrid g;
  g.name = "dotted";
  g.width = width;
  g.height = width;
  g.blocked.assign(static_cast<size_t>(width) * width, 0);
  for (int j = 1; j < width; j += step) {
    for (int i = 1; i < width; i += step) g.blocked[static_cast<size_t>(j) * width + i] = 1;
  }
  return g;
}

size_t BlockedCells(const OccupancyGrid& g) {
  size_t n = 0;
  for (uint8_t b : g.blocked) n += b;
  return n;
}

PlanRequest Query(PlannerKind planner, Vec2 start, Vec2 goal) {
  PlanRequest r;
  r.planner = planner;
  r.start = start;
  r.goal = goal;
  return r;
}

TEST(PreparedMapVisibility, OverTheNodeLimitThePlannerIsUnavailable) {
  const OccupancyGrid grid = DottedGrid(200, 2);
  // Four corners per isolated cell: the graph cannot be built.
  ASSERT_GT(4 * BlockedCells(grid), VisibilityGraph::kMaxNodes);
  auto prepared = PreparedMap::Create(grid, {});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const PreparedMap& pm = **prepared;
  const Vec2 start(0.5, 0.5), goal(198.5, 198.5);

  const PlanResult first = Plan(pm, Query(PlannerKind::kVisibility, start, goal));
  EXPECT_EQ(first.outcome, PlanOutcome::kPlannerUnavailable) << first.message;
  EXPECT_NE(first.message.find("visibility"), std::string::npos) << first.message;
  EXPECT_TRUE(first.path.empty());
  EXPECT_FALSE(pm.visibility_built());
  auto status = pm.visibility();
  EXPECT_EQ(status.status().code(), absl::StatusCode::kResourceExhausted);

  // Every later query is told the same, and the map still serves the
  // planners that do not need the graph.
  const PlanResult again = Plan(pm, Query(PlannerKind::kVisibility, start, goal));
  EXPECT_EQ(again.outcome, PlanOutcome::kPlannerUnavailable);
  EXPECT_EQ(again.message, first.message);
  for (PlannerKind kind : {PlannerKind::kSkeleton, PlannerKind::kDp, PlannerKind::kDpPlus}) {
    const PlanResult r = Plan(pm, Query(kind, start, goal));
    EXPECT_EQ(r.outcome, PlanOutcome::kOk) << PlannerKindName(kind) << ": " << r.message;
    // The straight diagonal is blocked by the dots on it; the path is no
    // shorter than the straight line and ends where asked.
    ASSERT_GE(r.path.size(), 2u);
    EXPECT_GE(r.length, (goal - start).norm() - 1e-9);
    EXPECT_EQ(r.path.front(), start);
    EXPECT_EQ(r.path.back(), goal);
  }
  EXPECT_EQ(PlanOutcomeName(PlanOutcome::kPlannerUnavailable), "PLANNER_UNAVAILABLE");
  EXPECT_EQ(OutcomeToStatus(PlanOutcome::kPlannerUnavailable, "x").code(),
            absl::StatusCode::kFailedPrecondition);
}

// A graph with a few thousand nodes: its build runs long enough to poll the
// stop condition many times.
OccupancyGrid MidSizeGrid() { return DottedGrid(120, 4); }

TEST(PreparedMapVisibility, AStoppedBuildDoesNotPoisonLaterQueries) {
  const OccupancyGrid grid = MidSizeGrid();
  auto prepared = PreparedMap::Create(grid, {});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const PreparedMap& pm = **prepared;
  const PlanRequest query = Query(PlannerKind::kVisibility, {0.5, 0.5}, {119.5, 118.5});

  const StopCondition expired(absl::Now() - absl::Seconds(1), nullptr);
  const PlanResult late = Plan(pm, query, expired);
  EXPECT_EQ(late.outcome, PlanOutcome::kDeadlineExceeded) << late.message;
  EXPECT_FALSE(pm.visibility_built());

  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  const PlanResult gone = Plan(pm, query, cancelled);
  EXPECT_EQ(gone.outcome, PlanOutcome::kCancelled) << gone.message;
  EXPECT_FALSE(pm.visibility_built());
  // dp_plus refines with the same graph on a map this small.
  const PlanResult dp_late =
      Plan(pm, Query(PlannerKind::kDpPlus, {0.5, 0.5}, {119.5, 118.5}), expired);
  EXPECT_EQ(dp_late.outcome, PlanOutcome::kDeadlineExceeded) << dp_late.message;
  EXPECT_FALSE(pm.visibility_built());

  // The next caller without a deadline builds the graph and gets exactly
  // what a map that never saw a stopped build answers.
  const PlanResult after = Plan(pm, query);
  ASSERT_EQ(after.outcome, PlanOutcome::kOk) << after.message;
  EXPECT_TRUE(pm.visibility_built());
  auto fresh = PreparedMap::Create(grid, {});
  ASSERT_TRUE(fresh.ok()) << fresh.status();
  const PlanResult want = Plan(**fresh, query);
  ASSERT_EQ(want.outcome, PlanOutcome::kOk);
  EXPECT_EQ(after.path, want.path);
  EXPECT_EQ(after.length, want.length);
  ASSERT_NE(pm.visibility_if_built(), nullptr);
  EXPECT_EQ(pm.visibility_if_built()->num_nodes(), 4 * BlockedCells(grid));

  // Once built, an expired deadline no longer matters for getting the graph.
  auto built = pm.visibility(expired);
  ASSERT_TRUE(built.ok()) << built.status();
  EXPECT_EQ(*built, pm.visibility_if_built());
}

}  // namespace
}  // namespace dpnav
