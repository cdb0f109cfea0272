// PlanFleet on a real in-process server (loopback), through the raw stub and
// through dpnav::Client: every answer is checked by the independent fleet
// checker (tests/testing/fleet_checker.h) on the map decoded from the same
// registration; bad requests get the codes of the status table.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dpnav/client.h"
#include "gtest/gtest.h"
#include "server/fleet_service.h"
#include "server/map_codec.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/fleet_checker.h"

namespace dpnav::server::testing {
namespace {

using dpnav::testing::CheckedRobot;
using dpnav::testing::CheckFleet;

constexpr double kRadius = 0.35;  // Below 1/2: one-cell corridors stay open.

// Row j of `rows` is grid row j (y from j to j + 1); '@' blocked.
v1::Map GridOf(const std::vector<std::string>& rows, const std::string& name) {
  v1::Map m;
  m.set_name(name);
  v1::OccupancyGrid* g = m.mutable_grid();
  g->set_width(static_cast<int>(rows[0].size()));
  g->set_height(static_cast<int>(rows.size()));
  g->set_resolution(1.0);
  std::string cells;
  for (const std::string& row : rows) {
    for (char c : row) cells.push_back(c == '@' ? 1 : 0);
  }
  g->set_cells(cells);
  return m;
}

// A corridor with a bay below x = 7 (the head-on swap of fleet_test).
std::vector<std::string> BayRows() {
  return {"@@@@@@@@@@@", "@.........@", "@@@@@@@.@@@", "@@@@@@@@@@@"};
}

v1::FleetRobot Robot(int64_t id, double sx, double sy, double gx, double gy,
                     double radius = kRadius, double speed = 1) {
  v1::FleetRobot r;
  r.set_id(id);
  *r.mutable_start() = P(sx, sy);
  *r.mutable_goal() = P(gx, gy);
  r.set_radius(radius);
  r.set_speed(speed);
  return r;
}

// The map the server plans on, decoded here from the registration.
Map DecodedMap(const v1::Map& map) {
  auto canonical = DecodeRegistration(map, v1::PrepareOptions(), MapLimits());
  EXPECT_TRUE(canonical.ok()) << canonical.status();
  return canonical.ok() ? *canonical->map : Map();
}

// The checker's verdict on the robots with paths, plus the response's own
// sums against the paths.
void ExpectValid(const v1::Map& map, const v1::PlanFleetRequest& request,
                 const v1::PlanFleetResponse& response) {
  ASSERT_EQ(response.robots_size(), request.robots_size());
  std::vector<CheckedRobot> robots;
  std::vector<TimedPath> paths;
  double sum = 0, makespan = 0;
  int solved = 0;
  for (int k = 0; k < request.robots_size(); ++k) {
    const v1::FleetRobot& r = request.robots(k);
    const v1::FleetRobotPlan& p = response.robots(k);
    EXPECT_EQ(p.id(), r.id());
    if (p.outcome() != v1::FLEET_OUTCOME_OK) continue;
    ++solved;
    TimedPath path;
    for (const v1::TimedPoint& q : p.path()) path.push_back({Vec2(q.x(), q.y()), q.t()});
    ASSERT_FALSE(path.empty());
    EXPECT_DOUBLE_EQ(p.arrival_s(), path.back().t);
    sum += path.back().t;
    makespan = std::max(makespan, path.back().t);
    robots.push_back({Vec2(r.start().x(), r.start().y()), Vec2(r.goal().x(), r.goal().y()),
                      r.radius(), r.speed() > 0 ? r.speed() : 1.0});
    paths.push_back(std::move(path));
  }
  EXPECT_EQ(response.solved_robots(), solved);
  EXPECT_EQ(response.solved(), solved == request.robots_size());
  EXPECT_NEAR(response.sum_of_costs_s(), sum, 1e-9);
  EXPECT_NEAR(response.makespan_s(), makespan, 1e-9);
  const absl::Status verdict = CheckFleet(DecodedMap(map), robots, paths);
  EXPECT_TRUE(verdict.ok()) << verdict;
}

class FleetRpcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer(TestOptions());
    ASSERT_NE(server_, nullptr);
    stub_ = Stub(server_->address());
    bay_ = GridOf(BayRows(), "bay");
    bay_id_ = MustRegister(*stub_, bay_);
    ASSERT_FALSE(bay_id_.empty());
  }

  v1::PlanFleetRequest SwapRequest() const {
    v1::PlanFleetRequest r;
    r.set_map_id(bay_id_);
    *r.add_robots() = Robot(1, 1.5, 1.5, 9.5, 1.5);
    *r.add_robots() = Robot(2, 9.5, 1.5, 1.5, 1.5);
    r.set_time_limit_s(2);
    r.set_max_orders(4);
    return r;
  }

  grpc::Status Call(const v1::PlanFleetRequest& r, v1::PlanFleetResponse* response,
                    absl::Duration timeout = absl::Seconds(60)) {
    auto ctx = Ctx(timeout);
    return stub_->PlanFleet(ctx.get(), r, response);
  }

  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
  v1::Map bay_;
  std::string bay_id_;
};

TEST_F(FleetRpcTest, HeadOnSwapInACorridorIsSolvedAndChecked) {
  v1::PlanFleetRequest req = SwapRequest();
  req.set_lower_bound(true);
  v1::PlanFleetResponse resp;
  const grpc::Status s = Call(req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_TRUE(resp.solved());
  ExpectValid(bay_, req, resp);
  // Alone, each robot drives the 8 cells of the corridor straight: 8 s.
  EXPECT_NEAR(resp.lower_bound_s(), 16, 1e-6);
  // Together one of them has to step into the bay and wait.
  EXPECT_GT(resp.sum_of_costs_s(), 16 + 1);
  EXPECT_GE(resp.orders_tried(), 1);
}

TEST_F(FleetRpcTest, WithoutABayOneRobotGetsNoConflictFreePath) {
  const v1::Map closed = GridOf({"@@@@@@@@@@@", "@.........@", "@@@@@@@@@@@"}, "closed");
  v1::PlanFleetRequest req = SwapRequest();
  req.set_map_id(MustRegister(*stub_, closed));
  v1::PlanFleetResponse resp;
  const grpc::Status s = Call(req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_FALSE(resp.solved());
  int blocked = 0;
  for (const v1::FleetRobotPlan& p : resp.robots()) {
    blocked += p.outcome() == v1::FLEET_OUTCOME_NO_CONFLICT_FREE_PATH;
  }
  EXPECT_EQ(blocked, 1);
  ExpectValid(closed, req, resp);
}

TEST_F(FleetRpcTest, RandomFleetsThroughTheClientLibraryAreChecked) {
  std::vector<std::string> rows(12, std::string(12, '.'));
  std::mt19937 rng(7);
  for (int k = 0; k < 14; ++k) rows[rng() % 12][rng() % 12] = '@';
  const v1::Map map = GridOf(rows, "random");
  ClientOptions options;
  options.target = server_->address();
  auto client = Client::Create(options);
  ASSERT_TRUE(client.ok()) << client.status();
  auto reg = (*client)->RegisterMap(map);
  ASSERT_TRUE(reg.ok()) << reg.status();
  for (uint32_t seed = 1; seed <= 3; ++seed) {
    // Distinct free cells, starts and goals.
    std::vector<std::pair<int, int>> free;
    for (int j = 0; j < 12; ++j) {
      for (int i = 0; i < 12; ++i) {
        if (rows[j][i] == '.') free.emplace_back(i, j);
      }
    }
    std::shuffle(free.begin(), free.end(), std::mt19937(seed));
    v1::PlanFleetRequest req;
    req.set_map_id(reg->map_id());
    for (int k = 0; k < 8; ++k) {
      const auto [si, sj] = free[2 * k];
      const auto [gi, gj] = free[2 * k + 1];
      *req.add_robots() = Robot(100 + k, si + 0.5, sj + 0.5, gi + 0.5, gj + 0.5);
    }
    req.set_time_limit_s(1);
    req.set_max_orders(3);
    req.set_seed(seed);
    auto resp = (*client)->PlanFleet(req);
    ASSERT_TRUE(resp.ok()) << resp.status();
    EXPECT_GT(resp->solved_robots(), 0);
    ExpectValid(map, req, *resp);
  }
}

TEST_F(FleetRpcTest, ARobotOnABlockedCellIsItsOwnOutcome) {
  v1::PlanFleetRequest req = SwapRequest();
  *req.add_robots() = Robot(3, 3.5, 0.5, 4.5, 1.5);  // Its start is a wall cell.
  v1::PlanFleetResponse resp;
  const grpc::Status s = Call(req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  ASSERT_EQ(resp.robots_size(), 3);
  EXPECT_EQ(resp.robots(2).outcome(), v1::FLEET_OUTCOME_START_OCCUPIED);
  EXPECT_EQ(resp.robots(0).outcome(), v1::FLEET_OUTCOME_OK);
  EXPECT_EQ(resp.robots(1).outcome(), v1::FLEET_OUTCOME_OK);
  ExpectValid(bay_, req, resp);
}

TEST_F(FleetRpcTest, ATimeLimitPastTheDeadlineStillAnswersThePlan) {
  // No order count: the planner improves until it stops, which must be
  // before the call's deadline, not at the time limit.
  v1::PlanFleetRequest req = SwapRequest();
  req.set_max_orders(0);
  req.set_time_limit_s(kFleetMaxTimeLimitS);
  v1::PlanFleetResponse resp;
  const grpc::Status s = Call(req, &resp, absl::Seconds(4));
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_TRUE(resp.solved());
  ExpectValid(bay_, req, resp);
}

TEST_F(FleetRpcTest, BadRequestsGetTheirCodes) {
  struct Case {
    const char* what;
    std::function<void(v1::PlanFleetRequest*)> edit;
    grpc::StatusCode code;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"no robots", [](v1::PlanFleetRequest* r) { r->clear_robots(); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"no map id", [](v1::PlanFleetRequest* r) { r->clear_map_id(); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"unknown map",
       [](v1::PlanFleetRequest* r) { r->set_map_id("m_0123456789abcdef0123456789abcdef"); },
       grpc::StatusCode::NOT_FOUND},
      {"nan start",
       [nan](v1::PlanFleetRequest* r) { r->mutable_robots(0)->mutable_start()->set_x(nan); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"negative radius", [](v1::PlanFleetRequest* r) { r->mutable_robots(1)->set_radius(-1); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"infinite speed", [](v1::PlanFleetRequest* r) { r->mutable_robots(1)->set_speed(INFINITY); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"same id twice", [](v1::PlanFleetRequest* r) { r->mutable_robots(1)->set_id(1); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"time limit over the cap",
       [](v1::PlanFleetRequest* r) { r->set_time_limit_s(kFleetMaxTimeLimitS + 1); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"nan time limit", [nan](v1::PlanFleetRequest* r) { r->set_time_limit_s(nan); },
       grpc::StatusCode::INVALID_ARGUMENT},
      {"too many robots",
       [](v1::PlanFleetRequest* r) {
         for (size_t k = 0; k < kFleetMaxRobots; ++k) {
           *r->add_robots() = Robot(static_cast<int64_t>(k + 10), 1.5, 1.5, 2.5, 1.5);
         }
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED},
  };
  for (const Case& c : cases) {
    v1::PlanFleetRequest req = SwapRequest();
    c.edit(&req);
    v1::PlanFleetResponse resp;
    const grpc::Status s = Call(req, &resp);
    EXPECT_EQ(s.error_code(), c.code) << c.what << ": " << s.error_message();
  }
}

}  // namespace
}  // namespace dpnav::server::testing
