// Worlds drawn from touching pieces (../shared/worlds/seams): every planner's
// paths on the pieces are valid on the truth world (the same free space with
// the pieces merged, flush boxes pushed past the border and corner contacts
// plugged), by the independent brute-force checker; dp_plus and visibility
// reach the scenario optimum, the truth world's exact optimum. Also the
// one-wall-in-two-pieces reproduction, which needs no shared data.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

constexpr PlannerKind kPlanners[] = {PlannerKind::kSkeleton, PlannerKind::kDp, PlannerKind::kDpPlus,
                                     PlannerKind::kVisibility};

PlanResult PlanWith(const PreparedMap& map, PlannerKind kind, const Vec2& s, const Vec2& g) {
  PlanRequest req;
  req.start = s;
  req.goal = g;
  req.planner = kind;
  return Plan(map, req);
}

// A 1000 x 1000 world with one wall across it drawn as two boxes touching
// along y = 500: the straight line (length 800) goes through the wall, every
// planner has to go round it... and there is no way round, since the wall is
// flush with both borders. With a gap at the top the way is over the wall.
TEST(SeamWorldsTest, WallInTwoPiecesIsOneWall) {
  RectWorld closed{"wall",
                   1000,
                   1000,
                   {Box{Vec2(400, 0), Vec2(500, 500)}, Box{Vec2(400, 500), Vec2(500, 1000)}}};
  auto prepared = PreparedMap::Create(closed, PrepareOptions{});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  for (PlannerKind kind : kPlanners) {
    const PlanResult r = PlanWith(**prepared, kind, Vec2(100, 500), Vec2(900, 500));
    EXPECT_EQ(r.outcome, PlanOutcome::kNoPath) << PlannerKindName(kind) << " length " << r.length;
  }
  RectWorld open = closed;
  open.obstacles[1].max.y() = 900;
  auto with_gap = PreparedMap::Create(open, PrepareOptions{});
  ASSERT_TRUE(with_gap.ok()) << with_gap.status();
  // Over the wall by its corners (400, 900) and (500, 900).
  const double optimum = std::hypot(300, 400) + 100 + std::hypot(400, 400);
  for (PlannerKind kind : kPlanners) {
    const PlanResult r = PlanWith(**with_gap, kind, Vec2(100, 500), Vec2(900, 500));
    ASSERT_TRUE(r.ok()) << PlannerKindName(kind) << ": " << r.message;
    EXPECT_TRUE(testing::IsValidPath(open, r.path).ok()) << testing::IsValidPath(open, r.path);
    EXPECT_GE(r.length, optimum * (1 - 1e-12)) << PlannerKindName(kind);
    if (kind == PlannerKind::kDpPlus || kind == PlannerKind::kVisibility) {
      EXPECT_NEAR(r.length, optimum, 1e-9 * optimum) << PlannerKindName(kind);
    }
  }
}

TEST(SeamWorldsTest, PathsOnPiecesAreValidOnTheTruthWorld) {
  DPNAV_REQUIRE_SHARED(shared);
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(shared) / "worlds" / "seams";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent";
  std::vector<fs::path> worlds;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".json" && name.find(".truth.") == std::string::npos) {
      worlds.push_back(e.path());
    }
  }
  std::sort(worlds.begin(), worlds.end());
  ASSERT_FALSE(worlds.empty());
  struct Tally {
    int ok = 0, invalid = 0, failed = 0, exact = 0;
    double worst = 1;
  };
  Tally tally[4];
  for (const fs::path& path : worlds) {
    fs::path truth_path = path;
    truth_path.replace_extension(".truth.json");
    fs::path scen_path = path;
    scen_path.replace_extension(".scen");
    auto pieces = ReadMapFile(path.string());
    ASSERT_TRUE(pieces.ok()) << pieces.status();
    auto truth = ReadMapFile(truth_path.string());
    ASSERT_TRUE(truth.ok()) << truth.status();
    auto queries = ReadScenarioFile(scen_path.string());
    ASSERT_TRUE(queries.ok()) << queries.status();
    auto prepared = PreparedMap::Create(*pieces, PrepareOptions{});
    ASSERT_TRUE(prepared.ok()) << prepared.status();
    for (size_t k = 0; k < queries->size(); ++k) {
      const ScenarioQuery& q = (*queries)[k];
      for (int p = 0; p < 4; ++p) {
        const PlannerKind kind = kPlanners[p];
        SCOPED_TRACE(::testing::Message()
                     << path.filename() << " query " << k << " " << PlannerKindName(kind));
        const PlanResult r = PlanWith(**prepared, kind, q.start, q.goal);
        if (!r.ok()) {
          ++tally[p].failed;
          ADD_FAILURE() << PlanOutcomeName(r.outcome) << ": " << r.message;
          continue;
        }
        const absl::Status on_truth = testing::IsValidPath(*truth, r.path);
        const absl::Status on_pieces = testing::IsValidPath(*pieces, r.path);
        EXPECT_TRUE(on_truth.ok()) << on_truth;
        EXPECT_EQ(on_pieces.ok(), on_truth.ok()) << on_pieces;
        if (!on_truth.ok()) {
          ++tally[p].invalid;
          continue;
        }
        ++tally[p].ok;
        EXPECT_GE(r.length, q.optimal * (1 - 1e-6));
        const double ratio = r.length / q.optimal;
        tally[p].worst = std::max(tally[p].worst, ratio);
        tally[p].exact += std::abs(ratio - 1) <= 1e-6;
        if (kind == PlannerKind::kDpPlus || kind == PlannerKind::kVisibility) {
          EXPECT_NEAR(r.length, q.optimal, 1e-6 * q.optimal);
        }
      }
    }
  }
  for (int p = 0; p < 4; ++p) {
    std::printf("seam worlds, %s: %d valid, %d invalid, %d failed, %d at the optimum, worst %.5f\n",
                std::string(PlannerKindName(kPlanners[p])).c_str(), tally[p].ok, tally[p].invalid,
                tally[p].failed, tally[p].exact, tally[p].worst);
  }
}

}  // namespace
}  // namespace dpnav
