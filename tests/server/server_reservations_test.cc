// Reservations over loopback gRPC (an in-process server): PlanPath with
// `reserve` plans each robot around the paths reserved before it on the map
// (the robots of successive calls checked together by the independent fleet
// checker, tests/testing/fleet_checker.h); ReleasePath and expiry end a
// reservation; UpdateMap reports the reservations the new version breaks;
// bad input gets the codes of the status table.
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "gtest/gtest.h"
#include "server/map_codec.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/fleet_checker.h"

namespace dpnav::server::testing {
namespace {

using dpnav::testing::CheckedRobot;
using dpnav::testing::CheckFleet;

constexpr double kRadius = 0.35;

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

// A corridor y 1..2 from x 1 to 10, with a bay below x = 7.
v1::Map BayMap() {
  return GridOf({"@@@@@@@@@@@", "@.........@", "@@@@@@@.@@@", "@@@@@@@@@@@"}, "bay");
}
v1::Map ClosedMap() { return GridOf({"@@@@@@@@@@@", "@.........@", "@@@@@@@@@@@"}, "closed"); }

class ReservationsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer(TestOptions());
    ASSERT_NE(server_, nullptr);
    stub_ = Stub(server_->address());
  }

  v1::PlanPathRequest Reserve(const std::string& map_id, v1::Point start, v1::Point goal,
                              double hold_s = 0) const {
    v1::PlanPathRequest r;
    r.set_map_id(map_id);
    *r.mutable_start() = start;
    *r.mutable_goal() = goal;
    r.mutable_reserve()->set_radius(kRadius);
    r.mutable_reserve()->set_hold_s(hold_s);
    return r;
  }

  grpc::Status Plan(const v1::PlanPathRequest& r, v1::PlanPathResponse* response) {
    auto ctx = Ctx(absl::Seconds(60));
    return stub_->PlanPath(ctx.get(), r, response);
  }

  // Plans and expects a reservation.
  v1::PlanPathResponse MustReserve(const v1::PlanPathRequest& r) {
    v1::PlanPathResponse resp;
    const grpc::Status s = Plan(r, &resp);
    EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
    EXPECT_EQ(resp.reserve_outcome(), v1::FLEET_OUTCOME_OK) << resp.message();
    EXPECT_FALSE(resp.reservation_id().empty());
    return resp;
  }

  grpc::Status Release(const std::string& map_id, const std::string& id) {
    v1::ReleasePathRequest r;
    r.set_map_id(map_id);
    r.set_reservation_id(id);
    v1::ReleasePathResponse resp;
    auto ctx = Ctx();
    return stub_->ReleasePath(ctx.get(), r, &resp);
  }

  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
};

// The reservations' robots on the first one's clock, checked together. A
// later robot is taken to wait at its start from the first departure on.
absl::Status CheckTogether(const v1::Map& map, const std::vector<v1::PlanPathRequest>& requests,
                           const std::vector<v1::PlanPathResponse>& responses) {
  auto canonical = DecodeRegistration(map, v1::PrepareOptions(), MapLimits());
  if (!canonical.ok()) return canonical.status();
  std::vector<CheckedRobot> robots;
  std::vector<TimedPath> paths;
  const int64_t t0 = responses[0].depart_unix_ms();
  for (size_t k = 0; k < requests.size(); ++k) {
    const Vec2 start(requests[k].start().x(), requests[k].start().y());
    const Vec2 goal(requests[k].goal().x(), requests[k].goal().y());
    robots.push_back({start, goal, kRadius, 1.0});
    const double dt = static_cast<double>(responses[k].depart_unix_ms() - t0) / 1e3;
    TimedPath path;
    if (dt > 0) path.push_back({start, 0});
    for (const v1::TimedPoint& q : responses[k].timed_path()) {
      path.push_back({Vec2(q.x(), q.y()), q.t() + dt});
    }
    paths.push_back(path);
  }
  return CheckFleet(*canonical->map, robots, paths);
}

TEST_F(ReservationsTest, TheSecondRobotIsPlannedAroundTheFirst) {
  const v1::Map map = BayMap();
  const std::string id = MustRegister(*stub_, map);
  const std::vector<v1::PlanPathRequest> reqs = {Reserve(id, P(1.5, 1.5), P(9.5, 1.5)),
                                                 Reserve(id, P(9.5, 1.5), P(1.5, 1.5))};
  std::vector<v1::PlanPathResponse> resps;
  for (const v1::PlanPathRequest& r : reqs) resps.push_back(MustReserve(r));
  ASSERT_EQ(resps.size(), 2u);
  EXPECT_NE(resps[0].reservation_id(), resps[1].reservation_id());
  // Alone, the first drives the corridor straight: 8 cells at 1 cell/s.
  ASSERT_GE(resps[0].timed_path_size(), 2);
  EXPECT_NEAR(resps[0].timed_path(resps[0].timed_path_size() - 1).t(), 8, 1e-9);
  EXPECT_NEAR(resps[0].length(), 8, 1e-9);
  EXPECT_GE(resps[1].depart_unix_ms(), resps[0].depart_unix_ms());
  EXPECT_GT(resps[1].reservation_expires_unix_ms(), resps[1].depart_unix_ms());
  const absl::Status verdict = CheckTogether(map, reqs, resps);
  EXPECT_TRUE(verdict.ok()) << verdict;
  // The second stepped into the bay (y > 2) to let the first pass.
  bool bay = false;
  for (const v1::TimedPoint& q : resps[1].timed_path()) bay = bay || q.y() > 2;
  EXPECT_TRUE(bay);
}

TEST_F(ReservationsTest, ReleaseOpensTheWay) {
  const std::string id = MustRegister(*stub_, ClosedMap());
  // A robot parked in the middle of the only corridor.
  const v1::PlanPathResponse parked = MustReserve(Reserve(id, P(5.5, 1.5), P(5.5, 1.5), 3600));
  v1::PlanPathResponse blocked;
  ASSERT_TRUE(Plan(Reserve(id, P(1.5, 1.5), P(9.5, 1.5)), &blocked).ok());
  EXPECT_EQ(blocked.reserve_outcome(), v1::FLEET_OUTCOME_NO_CONFLICT_FREE_PATH);
  EXPECT_EQ(blocked.outcome(), v1::OUTCOME_NO_PATH);
  EXPECT_TRUE(blocked.reservation_id().empty());
  EXPECT_EQ(blocked.timed_path_size(), 0);

  const grpc::Status released = Release(id, parked.reservation_id());
  ASSERT_TRUE(released.ok()) << released.error_message();
  MustReserve(Reserve(id, P(1.5, 1.5), P(9.5, 1.5)));
  EXPECT_EQ(Release(id, parked.reservation_id()).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ReservationsTest, AReservationExpiresAfterItsHold) {
  const std::string id = MustRegister(*stub_, ClosedMap());
  const v1::PlanPathResponse parked = MustReserve(Reserve(id, P(5.5, 1.5), P(5.5, 1.5), 0.2));
  // Its end by the server's clock (this process's), then the corridor is
  // open again.
  const absl::Time end = absl::FromUnixMillis(parked.reservation_expires_unix_ms());
  ASSERT_TRUE(
      WaitFor([&] { return absl::Now() > end + absl::Milliseconds(5); }, absl::Seconds(10)));
  MustReserve(Reserve(id, P(1.5, 1.5), P(9.5, 1.5)));
  EXPECT_EQ(Release(id, parked.reservation_id()).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(ReservationsTest, AnUpdateReportsTheReservationsItBreaks) {
  const std::string id = MustRegister(*stub_, BayMap());
  const v1::PlanPathResponse driving = MustReserve(Reserve(id, P(1.5, 1.5), P(9.5, 1.5), 3600));
  // Parked in the bay, out of the corridor.
  const v1::PlanPathResponse bay = MustReserve(Reserve(id, P(7.5, 2.5), P(7.5, 2.5), 3600));
  v1::UpdateMapRequest up;
  up.set_map_id(id);
  v1::Rectangle* box = up.add_block();
  box->set_min_x(4);
  box->set_min_y(1);
  box->set_max_x(5);
  box->set_max_y(2);
  v1::UpdateMapResponse resp;
  auto ctx = Ctx(absl::Seconds(60));
  const grpc::Status s = stub_->UpdateMap(ctx.get(), up, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  ASSERT_EQ(resp.broken_reservations_size(), 1);
  EXPECT_EQ(resp.broken_reservations(0), driving.reservation_id());
  EXPECT_NE(resp.broken_reservations(0), bay.reservation_id());
}

TEST_F(ReservationsTest, BadInputGetsItsCode) {
  const std::string id = MustRegister(*stub_, BayMap());
  auto code = [&](v1::PlanPathRequest r) {
    v1::PlanPathResponse resp;
    return Plan(r, &resp).error_code();
  };
  v1::PlanPathRequest r = Reserve(id, P(1.5, 1.5), P(9.5, 1.5));
  r.mutable_reserve()->set_radius(-1);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = Reserve(id, P(1.5, 1.5), P(9.5, 1.5));
  r.mutable_reserve()->set_hold_s(std::nan(""));
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = Reserve(id, P(1.5, 1.5), P(9.5, 1.5));
  r.mutable_reserve()->set_depart_unix_ms(absl::ToUnixMillis(absl::Now()) + int64_t{48} * 3600000);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = Reserve(id, P(1.5, 1.5), P(9.5, 1.5));
  r.add_waypoints()->mutable_position()->set_x(3);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  // The driving options of an order do not apply to a reserved timed path.
  r = Reserve(id, P(1.5, 1.5), P(9.5, 1.5));
  r.set_turning_radius(0.5);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  r = Reserve(id, P(1.5, 1.5), P(9.5, 1.5));
  r.set_min_clearance(0.2);
  EXPECT_EQ(code(r), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(code(Reserve("m_0123456789abcdef0123456789abcdef", P(1.5, 1.5), P(9.5, 1.5))),
            grpc::StatusCode::NOT_FOUND);
  // A start in a wall is the robot's outcome, not a fault of the call.
  v1::PlanPathResponse wall;
  ASSERT_TRUE(Plan(Reserve(id, P(3.5, 0.5), P(9.5, 1.5)), &wall).ok());
  EXPECT_EQ(wall.reserve_outcome(), v1::FLEET_OUTCOME_START_OCCUPIED);
  EXPECT_TRUE(wall.reservation_id().empty());
  EXPECT_EQ(Release(id, "").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Release(id, std::string(65, 'r')).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(Release(id, "rsv-none").error_code(), grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace dpnav::server::testing
