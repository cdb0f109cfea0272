// PlanPath's clearance/length dial (clearance_weight) through the real
// server on loopback, on the wall map (a 20 x 60 box in a 100 x 100 plane):
// the weight's ends are the server's own dp_plus and skeleton answers, the
// clearance asked for is the weight times the skeleton path's greatest
// clearance as measured here, it is kept outside the reported passages by
// the test's own distance, and more weight costs length. Tours take the dial
// too; bad weights, and a weight with min_clearance or a reservation, are
// INVALID_ARGUMENT.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

// The distance from (x, y) to the wall box and the plane's border.
double WallDistance(double x, double y) {
  const double dx = std::max({40 - x, 0.0, x - 60}), dy = std::max({20 - y, 0.0, y - 80});
  return std::min({std::hypot(dx, dy), x, 100 - x, y, 100 - y});
}

// Calls f(x, y, segment) at 1000 points per segment of the answer's path.
template <typename F>
void Sample(const v1::PlanPathResponse& r, F f) {
  for (int i = 0; i + 1 < r.path_size(); ++i) {
    const v1::Point a = r.path(i), b = r.path(i + 1);
    for (int k = 0; k <= 1000; ++k) {
      f(a.x() + (b.x() - a.x()) * k / 1000, a.y() + (b.y() - a.y()) * k / 1000, i);
    }
  }
}

double PathLength(const v1::PlanPathResponse& r) {
  double l = 0;
  for (int i = 0; i + 1 < r.path_size(); ++i) {
    l += std::hypot(r.path(i + 1).x() - r.path(i).x(), r.path(i + 1).y() - r.path(i).y());
  }
  return l;
}

v1::PlanPathResponse MustPlan(v1::PathPlanner::Stub& stub, const v1::PlanPathRequest& req) {
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub.PlanPath(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(resp.outcome(), v1::OUTCOME_OK) << resp.message();
  return resp;
}

// The path keeps the answer's clearance_target outside its passages, by the
// test's own distance; each passage keeps at most that.
void ExpectTargetKept(const v1::PlanPathResponse& r) {
  double outside = std::numeric_limits<double>::infinity();
  Sample(r, [&](double x, double y, int i) {
    const double d = WallDistance(x, y);
    EXPECT_GE(d, 0);
    for (const v1::ClearancePassage& f : r.clearance_fallbacks()) {
      if (i >= f.first_vertex() && i < f.last_vertex()) return;
    }
    outside = std::min(outside, d);
  });
  EXPECT_GE(outside, r.clearance_target() - 1e-9);
  for (const v1::ClearancePassage& f : r.clearance_fallbacks()) {
    EXPECT_LE(f.clearance(), r.clearance_target() + 1e-9);
  }
}

TEST(ServerClearanceDial, TheWeightRunsFromTheShortestToTheSkeletonPath) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  const v1::PlanPathRequest plain = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  const v1::PlanPathResponse shortest = MustPlan(*stub, plain);
  v1::PlanPathRequest sk = plain;
  sk.mutable_options()->set_planner(v1::PLANNER_SKELETON);
  const v1::PlanPathResponse skeleton = MustPlan(*stub, sk);
  double widest = 0;
  Sample(skeleton, [&](double x, double y, int) { widest = std::max(widest, WallDistance(x, y)); });
  ASSERT_GT(widest, 10);                           // The plane beside the box is 40 wide.
  const double step = PathLength(skeleton) / 512;  // The dial's sampling.

  std::vector<double> lengths;
  for (double w : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    v1::PlanPathRequest req = plain;
    req.set_clearance_weight(w);
    const v1::PlanPathResponse r = MustPlan(*stub, req);
    ASSERT_GE(r.path_size(), 2) << w;
    EXPECT_LE(r.clearance_target(), w * (widest + 0.01) + 1e-9) << w;
    EXPECT_GE(r.clearance_target(), w * (widest - step / 2 - 0.01) - 1e-9) << w;
    ExpectTargetKept(r);
    EXPECT_NEAR(r.length(), PathLength(r), 1e-6);
    lengths.push_back(r.length());
    if (w == 0) {
      EXPECT_EQ(r.path_size(), shortest.path_size());
      EXPECT_NEAR(r.length(), shortest.length(), 1e-9);
      EXPECT_EQ(r.clearance_fallbacks_size(), 0);
    }
    if (w == 1) {
      EXPECT_EQ(r.path_size(), skeleton.path_size());
      EXPECT_NEAR(r.length(), skeleton.length(), 1e-9);
      ASSERT_EQ(r.clearance_fallbacks_size(), 1);
      EXPECT_EQ(r.clearance_fallbacks(0).last_vertex(), r.path_size() - 1);
    }
    if (w == 0.5) {
      EXPECT_GT(r.min_clearance(), shortest.min_clearance() + 1) << "dial at 0.5";
    }
  }
  for (size_t k = 1; k < lengths.size(); ++k) EXPECT_GE(lengths[k], lengths[k - 1] - 1e-6) << k;
  EXPECT_GT(lengths.back(), lengths.front() + 5);
}

TEST(ServerClearanceDial, ATourTakesTheDial) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  v1::Waypoint* via = req.add_waypoints();
  *via->mutable_position() = P(50, 90);
  via->set_allowed_deviation(3);
  req.set_clearance_weight(0.5);
  const v1::PlanPathResponse r = MustPlan(*stub, req);
  EXPECT_EQ(r.waypoints_reached(), 1);
  EXPECT_GT(r.clearance_target(), 4);
  ExpectTargetKept(r);
  bool visited = false;  // The waypoint's disc, passed by some sampled point.
  Sample(r, [&](double x, double y, int) {
    visited = visited || std::hypot(x - 50, y - 90) <= 3 + 0.1;
  });
  EXPECT_TRUE(visited);
}

TEST(ServerClearanceDial, BadWeightsAreInvalidArgument) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  for (int k = 0; k < 6; ++k) {
    v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
    req.set_clearance_weight(k == 0   ? -0.1
                             : k == 1 ? 1.5
                             : k == 2 ? std::numeric_limits<double>::quiet_NaN()
                             : k == 3 ? std::numeric_limits<double>::infinity()
                                      : 0.5);
    if (k == 4) req.set_min_clearance(2);
    if (k == 5) req.mutable_reserve()->set_speed(1);
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub->PlanPath(ctx.get(), req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << k;
    EXPECT_NE(s.error_message().find(k == 5 ? "clearance_weight" : "clearance"), std::string::npos)
        << s.error_message();
  }
}

}  // namespace
}  // namespace dpnav::server
