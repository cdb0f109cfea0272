// Tests of the reactor-side request checks (server/request_validation.h).
#include "server/request_validation.h"

#include <cmath>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

TEST(RequestValidation, EveryNonFiniteCoordinateIsRefused) {
  const std::string id = "m_0123456789abcdef0123456789abcdef";
  for (const double bad : {std::nan(""), double{INFINITY}, -double{INFINITY}}) {
    for (int field = 0; field < 4; ++field) {
      v1::PlanPathRequest r;
      r.set_map_id(id);
      *r.mutable_start() = testing::P(1, 2);
      *r.mutable_goal() = testing::P(3, 4);
      v1::Point* p = field < 2 ? r.mutable_start() : r.mutable_goal();
      field % 2 == 0 ? p->set_x(bad) : p->set_y(bad);
      EXPECT_EQ(CheckPlanPath(r).code(), absl::StatusCode::kInvalidArgument) << field << bad;
      v1::PlanQuery q;
      *q.mutable_start() = r.start();
      *q.mutable_goal() = r.goal();
      const absl::Status item = CheckPlanQuery(q, 7);
      EXPECT_EQ(item.code(), absl::StatusCode::kInvalidArgument) << field << bad;
      EXPECT_THAT(std::string(item.message()), ::testing::HasSubstr("queries[7]"));
    }
    v1::ValidatePathRequest v;
    v.set_map_id(id);
    *v.add_path() = testing::P(1, 1);
    *v.add_path() = testing::P(2, bad);
    EXPECT_EQ(CheckValidatePath(v, 100).code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  // Finite values pass, however large.
  v1::PlanPathRequest ok;
  ok.set_map_id(id);
  *ok.mutable_start() = testing::P(-1e300, 1e300);
  *ok.mutable_goal() = testing::P(0, -0.0);
  EXPECT_TRUE(CheckPlanPath(ok).ok());
  // A batch's points are its items' concern, not the request's.
  v1::PlanPathsRequest batch;
  batch.set_map_id(id);
  *batch.add_queries()->mutable_start() = testing::P(std::nan(""), 0);
  EXPECT_TRUE(CheckPlanPaths(batch, 10).ok());
}
}  // namespace
}  // namespace dpnav::server
