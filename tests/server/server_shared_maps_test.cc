// A fleet manager's view of ../shared: register a paper world (JSON), a
// MovingAI benchmark map and a ROS map_server map over gRPC as encoded files,
// plan their reference queries, and compare with the published optima.
// Skipped when ../shared is absent.
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "testing/test_support.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

struct Query {
  v1::Point start, goal;
  double optimum;
};

// MovingAI scenario layout with world coordinates: bucket map w h sx sy gx gy opt.
std::vector<Query> ReadWorldScen(const std::string& path, int n) {
  std::vector<Query> out;
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);  // version
  while (static_cast<int>(out.size()) < n && std::getline(in, line)) {
    std::vector<std::string> f = absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (f.size() < 9) continue;
    double v[5];
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(absl::SimpleAtod(f[4 + k], &v[k])) << line;
    out.push_back({P(v[0], v[1]), P(v[2], v[3]), v[4]});
  }
  return out;
}

// <scen>.optimal.csv: sx,sy,gx,gy,euclidean_optimal with cell centres.
std::vector<Query> ReadOptimalCsv(const std::string& path, int n) {
  std::vector<Query> out;
  std::istringstream in(ReadFile(path));
  std::string line;
  std::getline(in, line);  // header
  while (static_cast<int>(out.size()) < n && std::getline(in, line)) {
    std::vector<std::string> f = absl::StrSplit(line, ',');
    if (f.size() < 5) continue;
    double v[5];
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(absl::SimpleAtod(f[k], &v[k])) << line;
    out.push_back({P(v[0], v[1]), P(v[2], v[3]), v[4]});
  }
  return out;
}

void PlanAndCompare(v1::PathPlanner::Stub& stub, const v1::Map& map,
                    const std::vector<Query>& queries) {
  v1::RegisterMapResponse reg;
  const grpc::Status rs = Register(stub, map, &reg);
  ASSERT_TRUE(rs.ok()) << map.name() << ": " << rs.error_message();
  ASSERT_FALSE(queries.empty());
  for (v1::Planner planner : {v1::PLANNER_VISIBILITY, v1::PLANNER_DP_PLUS}) {
    v1::PlanPathsRequest req;
    req.set_map_id(reg.map_id());
    req.mutable_options()->set_planner(planner);
    for (const Query& q : queries) {
      *req.add_queries()->mutable_start() = q.start;
      *req.mutable_queries(req.queries_size() - 1)->mutable_goal() = q.goal;
    }
    v1::PlanPathsResponse resp;
    auto ctx = Ctx(absl::Seconds(60));
    const grpc::Status s = stub.PlanPaths(ctx.get(), req, &resp);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(resp.results_size(), static_cast<int>(queries.size()));
    for (size_t k = 0; k < queries.size(); ++k) {
      const v1::PlanPathResponse& r = resp.results(static_cast<int>(k));
      ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << map.name() << " #" << k << ": " << r.message();
      const double opt = queries[k].optimum;
      const double tol = 1e-3 + 1e-7 * opt;  // The files print 4 to 9 decimals.
      EXPECT_GE(r.length(), opt - tol) << map.name() << " #" << k << " planner " << planner;
      if (planner == v1::PLANNER_VISIBILITY) {
        EXPECT_NEAR(r.length(), opt, tol) << map.name() << " #" << k;
      }
      v1::ValidatePathRequest v;
      v.set_map_id(reg.map_id());
      *v.mutable_path() = r.path();
      v1::ValidatePathResponse valid;
      auto vctx = Ctx();
      ASSERT_TRUE(stub.ValidatePath(vctx.get(), v, &valid).ok());
      EXPECT_TRUE(valid.valid()) << map.name() << " #" << k << ": " << valid.message();
    }
  }
}

class ServerSharedMaps : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer(TestOptions());
    stub_ = Stub(server_->address());
  }
  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
};

TEST_F(ServerSharedMaps, PaperWorldAsJson) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string base = shared + "/worlds/paper/rect-020-s2026";
  v1::Map m;
  m.set_name("rect-020");
  m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_RECT_WORLD_JSON);
  m.mutable_encoded()->set_data(ReadFile(base + ".json"));
  PlanAndCompare(*stub_, m, ReadWorldScen(base + ".scen", 10));
}

TEST_F(ServerSharedMaps, MovingAiMap) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string base = shared + "/maps/movingai/den520d";
  v1::Map m;
  m.set_name("den520d");
  m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_MOVINGAI);
  m.mutable_encoded()->set_data(ReadFile(base + ".map"));
  PlanAndCompare(*stub_, m, ReadOptimalCsv(base + "-random-1.scen.optimal.csv", 10));
}

TEST_F(ServerSharedMaps, RosMap) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string base = shared + "/maps/ros/depot";
  v1::Map m;
  m.set_name("depot");
  m.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_ROS_YAML);
  m.mutable_encoded()->set_data(ReadFile(base + ".yaml"));
  m.mutable_encoded()->set_image(ReadFile(base + ".pgm"));
  PlanAndCompare(*stub_, m, ReadWorldScen(base + ".scen", 10));
}

}  // namespace
}  // namespace dpnav::server
