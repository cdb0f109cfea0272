// Regression tests for what the fuzzers in tests/fuzz found; each test names
// its reproducer in tests/fuzz/corpus/<target>/ (replayed by the
// fuzz_replay_<target> ctests). The sanitizer findings show as failures in
// the asan-ubsan build; here the tests pin the answer the input must get.
#include <gtest/gtest.h>

#include <memory>

#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"

namespace dpnav {
namespace {

RectWorld TenByTen() {
  RectWorld w;
  w.name = "fuzz_rect";
  w.width = 10;
  w.height = 10;
  w.obstacles = {Box{Vec2(2, 2), Vec2(4, 8)}, Box{Vec2(5, 0), Vec2(6, 6)},
                 Box{Vec2(7, 7), Vec2(9.5, 8)}};
  return w;
}

// plan_path_request/crash-huge-radius-rect-buckets: robot_radius 6.2e32 grew
// the obstacles far past int range, and the collision index cast their
// bucket coordinates to int before clamping (UBSan: float-cast-overflow).
TEST(FuzzRegression, HugeRobotRadiusBlocksTheWholeRectWorld) {
  auto inflated = InflateMap(Map(TenByTen()), 6.23e32);
  ASSERT_TRUE(inflated.ok()) << inflated.status();
  const RectCollisionChecker checker(std::get<RectWorld>(*inflated));
  EXPECT_FALSE(checker.PointFree(Vec2(1, 1)));
  EXPECT_FALSE(checker.PointFree(Vec2(9.9, 9.9)));
  EXPECT_FALSE(checker.SegmentFree(Vec2(0.5, 9.5), Vec2(9.5, 9.5)));

  PrepareOptions options;
  options.robot_radius = 6.23e32;
  options.raster_resolution = 0.25;
  auto prepared = PreparedMap::Create(Map(TenByTen()), options);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  PlanRequest request;
  request.start = Vec2(1.5, 2);
  request.goal = Vec2(5.5, 9);
  const PlanResult result = Plan(**prepared, request);
  EXPECT_EQ(result.outcome, PlanOutcome::kStartOccupied) << result.message;
}

}  // namespace
}  // namespace dpnav
