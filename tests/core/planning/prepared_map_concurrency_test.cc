// Many threads planning on one shared PreparedMap (as the server's workers
// do) get exactly the results of planning alone, with every planner. Meant
// above all for the TSan build (scripts/test-sanitizers.sh), where core/ is
// fully instrumented: a data race in the planners, their thread_local scratch
// or the lazily built visibility graph fails it there; in the ordinary build
// it checks that the results do not depend on the thread or the order.
#include <algorithm>
#include <atomic>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/planning/plan_types.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

constexpr int kThreads = 6;
constexpr int kRounds = 2;
constexpr int kQueriesPerPlanner = 5;
constexpr PlannerKind kPlanners[] = {PlannerKind::kVisibility, PlannerKind::kSkeleton,
                                     PlannerKind::kDp, PlannerKind::kDpPlus};

// Small rasters keep preparation (and the run under TSan) short.
PrepareOptions OptionsFor(const Map& map) {
  PrepareOptions o;
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    o.raster_resolution = std::max(w->width, w->height) / 128;
  }
  return o;
}

std::vector<PlanRequest> MakeRequests(const Map& map, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<PlanRequest> out;
  for (PlannerKind planner : kPlanners) {
    for (int k = 0; k < kQueriesPerPlanner; ++k) {
      auto s = testing::RandomFreePoint(map, rng);
      auto g = testing::RandomFreePoint(map, rng);
      if (!s || !g) continue;
      PlanRequest r;
      r.start = *s;
      r.goal = *g;
      r.planner = planner;
      out.push_back(r);
    }
  }
  return out;
}

// What must not depend on the thread (timings may).
void ExpectSameResult(const PlanResult& want, const PlanResult& got, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(got.outcome, want.outcome) << got.message;
  EXPECT_EQ(got.message, want.message);
  EXPECT_EQ(got.path, want.path);
  EXPECT_EQ(got.length, want.length);
  EXPECT_EQ(got.initial_length, want.initial_length);
  EXPECT_EQ(got.goal_adjusted, want.goal_adjusted);
  EXPECT_EQ(got.visibility_fallback, want.visibility_fallback);
  EXPECT_EQ(got.counters.expanded_nodes, want.counters.expanded_nodes);
  EXPECT_EQ(got.counters.dp_iterations, want.counters.dp_iterations);
}

void CheckConcurrentPlanningMatchesSerial(const Map& map, uint64_t seed) {
  SCOPED_TRACE(MapName(map));
  const std::vector<PlanRequest> requests = MakeRequests(map, seed);
  ASSERT_GE(requests.size(), 8u);

  // Reference: one thread, its own PreparedMap.
  auto serial_map = PreparedMap::Create(map, OptionsFor(map));
  ASSERT_TRUE(serial_map.ok()) << serial_map.status();
  std::vector<PlanResult> want;
  int ok = 0;
  for (const PlanRequest& r : requests) {
    want.push_back(Plan(**serial_map, r));
    ok += want.back().ok();
  }
  EXPECT_GT(ok, 0) << "no query found a path: the comparison would be weak";

  // A fresh PreparedMap, so that its visibility graph is built lazily while the
  // threads race for it.
  auto shared = PreparedMap::Create(map, OptionsFor(map));
  ASSERT_TRUE(shared.ok()) << shared.status();
  ASSERT_FALSE((*shared)->visibility_built());
  const std::shared_ptr<const PreparedMap> pm = *shared;

  std::vector<std::vector<PlanResult>> got(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Start together so the first calls overlap.
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      std::vector<PlanResult>& out = got[t];
      out.resize(requests.size() * kRounds);
      // Each thread walks the requests from its own offset, so different
      // planners and queries run side by side.
      for (size_t n = 0; n < out.size(); ++n) {
        const size_t k = (n + static_cast<size_t>(t) * 3) % requests.size();
        out[n] = Plan(*pm, requests[k]);
      }
    });
  }
  for (auto& th : threads) th.join();

  EXPECT_TRUE(pm->visibility_built());
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(got[t].size(), requests.size() * kRounds);
    for (size_t n = 0; n < got[t].size(); ++n) {
      const size_t k = (n + static_cast<size_t>(t) * 3) % requests.size();
      ExpectSameResult(want[k], got[t][n],
                       "thread " + std::to_string(t) + ", request " + std::to_string(k) + " (" +
                           std::string(PlannerKindName(requests[k].planner)) + ")");
    }
  }
}

TEST(PreparedMapConcurrency, RectWorldPlansEqualTheSingleThreadedOnes) {
  testing::RandomRectOptions o;
  o.min_size = 60;
  o.max_size = 100;
  o.min_obstacles = 8;
  o.max_obstacles = 12;
  // (Seed 42 draws a box over the whole map since the worlds are drawn from
  // touching pieces.)
  CheckConcurrentPlanningMatchesSerial(testing::RandomRectWorld(43, o), 43);
}

TEST(PreparedMapConcurrency, GridPlansEqualTheSingleThreadedOnes) {
  testing::RandomGridOptions o;
  o.min_size = 30;
  o.max_size = 40;
  o.max_density = 0.2;
  CheckConcurrentPlanningMatchesSerial(testing::RandomGrid(7, o), 7);
}

}  // namespace
}  // namespace dpnav
