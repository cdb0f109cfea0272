// Tests of the scenario readers (core/scenario.h): both MovingAI layouts,
// malformed lines, optimal.csv, and every scenario file in ../shared.
#include "core/io/scenario.h"

#include <filesystem>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "testing/param_name.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Scenario, ParsesTabsSpacesVersionsAndCrlf) {
  auto a = ParseScenario(
      "version 1\n0\tden.map\t256\t257\t1\t2\t3\t4\t5.5\n"
      "7 den.map 256 257 10 20 30 40 1e2\r\n\n");
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->size(), 2u);
  EXPECT_EQ((*a)[0].bucket, 0);
  EXPECT_EQ((*a)[0].map, "den.map");
  EXPECT_EQ((*a)[0].map_width, 256);
  EXPECT_EQ((*a)[0].map_height, 257);
  EXPECT_EQ((*a)[0].start, Vec2(1, 2));
  EXPECT_EQ((*a)[0].goal, Vec2(3, 4));
  EXPECT_EQ((*a)[0].optimal, 5.5);
  EXPECT_EQ((*a)[1].bucket, 7);
  EXPECT_EQ((*a)[1].optimal, 100);

  auto b = ParseScenario("version 1.0\n0 w.json 30.2 15.35 28.675 12.625 12.025 8.175 17.2\n");
  ASSERT_TRUE(b.ok()) << b.status();
  ASSERT_EQ(b->size(), 1u);
  EXPECT_EQ((*b)[0].start, Vec2(28.675, 12.625));

  auto c = ParseScenario("0 w.json 1 1 0 0 1 1 1.4\n");  // No version line.
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->size(), 1u);

  auto empty = ParseScenario("version 1\n");
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

// A malformed scenario: its name and its text.
struct BadScenario {
  const char* name;
  std::string text;
};

void PrintTo(const BadScenario& c, std::ostream* os) { *os << c.name; }

class ScenarioRejects : public ::testing::TestWithParam<BadScenario> {};

TEST_P(ScenarioRejects, MalformedLines) {
  const auto& [name, text] = GetParam();
  auto s = ParseScenario(text);
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << name << ": " << s.status();
  EXPECT_THAT(s.status().message(), HasSubstr("line")) << name;
}

INSTANTIATE_TEST_SUITE_P(Rows, ScenarioRejects,
                         ::testing::ValuesIn(std::vector<BadScenario>{
                             {"version 2", "version 2\n"},
                             {"version text", "version one\n"},
                             {"late version", "0 m 1 1 0 0 0 0 0\nversion 1\n"},
                             {"too few fields", "0 m 1 1 0 0 0 0\n"},
                             {"too many fields", "0 m 1 1 0 0 0 0 0 0\n"},
                             {"bucket not integer", "x m 1 1 0 0 0 0 0\n"},
                             {"coordinate not number", "0 m 1 1 a 0 0 0 0\n"},
                             {"NaN coordinate", "0 m 1 1 nan 0 0 0 0\n"},
                             {"infinite coordinate", "0 m 1 1 0 inf 0 0 0\n"},
                             {"infinite optimal", "0 m 1 1 0 0 0 0 -inf\n"},
                             {"comma separated", "0,m,1,1,0,0,0,0,0\n"},
                         }),
                         [](const ::testing::TestParamInfo<BadScenario>& info) {
                           return testing::ParamTestName(info.param.name);
                         });

TEST(Scenario, ErrorNamesTheLine) {
  auto s = ParseScenario("version 1\n0 m 1 1 0 0 0 0 0\n\n0 m 1 1 0 0 0 0\n");
  EXPECT_THAT(s.status().message(), HasSubstr("line 4"));
}

TEST(Scenario, QueryPointsUseCellCentresForMovingAiOnly) {
  ScenarioQuery q;
  q.start = Vec2(3, 4);
  q.goal = Vec2(0, 7);
  auto [s, g] = QueryPoints(MapFormat::kMovingAi, q);
  EXPECT_EQ(s, Vec2(3.5, 4.5));
  EXPECT_EQ(g, Vec2(0.5, 7.5));
  for (MapFormat f : {MapFormat::kRosYaml, MapFormat::kRectWorldJson}) {
    auto [s2, g2] = QueryPoints(f, q);
    EXPECT_EQ(s2, q.start);
    EXPECT_EQ(g2, q.goal);
  }
}

TEST(OptimalCsv, ParsesAndRejects) {
  auto a = ParseOptimalCsv("sx,sy,gx,gy,euclidean_optimal\n228.5,115.5,123.5,167.5,156.9\r\n");
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ((*a)[0].start, Vec2(228.5, 115.5));
  EXPECT_EQ((*a)[0].goal, Vec2(123.5, 167.5));
  EXPECT_EQ((*a)[0].optimal, 156.9);

  EXPECT_FALSE(ParseOptimalCsv("").ok());
  EXPECT_FALSE(ParseOptimalCsv("a,b\n1,2\n").ok());
  EXPECT_FALSE(ParseOptimalCsv("sx,sy,gx,gy,euclidean_optimal\n1,2,3,4\n").ok());
  EXPECT_FALSE(ParseOptimalCsv("sx,sy,gx,gy,euclidean_optimal\n1,2,3,4,x\n").ok());
  EXPECT_FALSE(ParseOptimalCsv("sx,sy,gx,gy,euclidean_optimal\n1,2,3,4,nan\n").ok());
}

TEST(Scenario, FileErrors) {
  EXPECT_EQ(ReadScenarioFile("/nonexistent/dpnav/x.scen").status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(ReadOptimalCsv("/nonexistent/dpnav/x.csv").status().code(),
            absl::StatusCode::kNotFound);
}

TEST(SharedScenarios, EveryScenarioFileParsesAndMatchesItsOptimalCsv) {
  DPNAV_REQUIRE_SHARED(shared);
  int files = 0;
  for (const char* sub :
       {"maps/movingai", "maps/ros", "maps/ros/aws_small_warehouse_002", "worlds/paper"}) {
    const fs::path dir = fs::path(shared) / sub;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() != ".scen") continue;
      auto s = ReadScenarioFile(e.path().string());
      ASSERT_TRUE(s.ok()) << e.path() << ": " << s.status();
      ASSERT_FALSE(s->empty()) << e.path();
      ++files;
      const fs::path csv = e.path().string() + ".optimal.csv";
      if (!fs::exists(csv)) continue;
      auto o = ReadOptimalCsv(csv.string());
      ASSERT_TRUE(o.ok()) << csv << ": " << o.status();
      ASSERT_EQ(o->size(), s->size()) << csv;
      for (size_t k = 0; k < s->size(); ++k) {
        const auto [start, goal] = QueryPoints(MapFormat::kMovingAi, (*s)[k]);
        EXPECT_EQ((*o)[k].start, start) << csv << " line " << k;
        EXPECT_EQ((*o)[k].goal, goal) << csv << " line " << k;
        // The Euclidean optimum never exceeds the octile one (some files
        // round the octile length to 2 decimals).
        EXPECT_LE((*o)[k].optimal, (*s)[k].optimal + 0.006) << csv << " line " << k;
      }
    }
  }
  EXPECT_GE(files, 30);
}

}  // namespace
}  // namespace dpnav
