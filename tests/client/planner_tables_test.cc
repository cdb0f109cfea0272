// Every planner kind round-trips through every layer's table: core's
// registry (names, ParsePlannerKind), the server's kind <-> dpnav.v1.Planner
// rows and the client's names derived from the proto enum; and every
// dpnav.v1.Planner value has a planner behind it.
#include <set>
#include <string>

#include "core/planning/plan_types.h"
#include "core/planning/planner_registry.h"
#include "dpnav/client.h"
#include "google/protobuf/descriptor.h"
#include "gtest/gtest.h"
#include "server/request_validation.h"
#include "server/status_mapping.h"

namespace dpnav {
namespace {

TEST(PlannerTables, EveryKindRoundTripsThroughEveryLayer) {
  std::set<int> protos;
  for (const PlannerInfo& p : AllPlanners()) {
    SCOPED_TRACE(std::string(p.name));
    EXPECT_EQ(&GetPlannerInfo(p.kind), &p);
    EXPECT_EQ(PlannerKindName(p.kind), p.name);
    auto parsed = ParsePlannerKind(p.name);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(*parsed, p.kind);
    EXPECT_NE(p.search, nullptr);
    EXPECT_EQ(p.uses_dp_options, p.refine != nullptr);
    if (p.uses_dp_options) {
      EXPECT_GE(p.default_window, 1);
      EXPECT_EQ(p.default_window % 2, 1);
      EXPECT_GE(p.default_max_iterations, 1);
      EXPECT_LE(p.default_max_iterations, kMaxDpIterations);
    }

    // Server: kind -> proto -> kind.
    const v1::Planner proto = server::ToProtoPlanner(p.kind);
    EXPECT_NE(proto, v1::PLANNER_UNSPECIFIED);
    EXPECT_EQ(server::FromProtoPlanner(proto), p.kind);
    auto validated = server::ToPlannerKind(proto);
    ASSERT_TRUE(validated.ok()) << validated.status();
    EXPECT_EQ(*validated, p.kind);
    protos.insert(proto);

    // Client: core's name -> the proto enum -> the same name.
    auto from_name = PlannerFromName(std::string(p.name));
    ASSERT_TRUE(from_name.ok()) << from_name.status();
    EXPECT_EQ(*from_name, proto);
    EXPECT_EQ(PlannerName(proto), p.name);
  }
  EXPECT_EQ(protos.size(), AllPlanners().size());

  // Every value of the proto enum but UNSPECIFIED is one of those planners.
  const google::protobuf::EnumDescriptor* d = v1::Planner_descriptor();
  for (int k = 0; k < d->value_count(); ++k) {
    const auto proto = static_cast<v1::Planner>(d->value(k)->number());
    if (proto == v1::PLANNER_UNSPECIFIED) continue;
    EXPECT_EQ(protos.count(proto), 1u) << d->value(k)->name();
  }
  EXPECT_EQ(server::FromProtoPlanner(v1::PLANNER_UNSPECIFIED), PlannerKind::kDpPlus);
}

TEST(PlannerTables, UnknownPlannersAreRejectedWithTheList) {
  auto core = ParsePlannerKind("astar");
  ASSERT_FALSE(core.ok());
  EXPECT_EQ(core.status().message(),
            "unknown planner 'astar' (expected dp_plus, dp, skeleton or visibility)");
  auto client_side = PlannerFromName("astar");
  ASSERT_FALSE(client_side.ok());
  EXPECT_EQ(client_side.status().message(), core.status().message());
  EXPECT_EQ(PlannerName(static_cast<v1::Planner>(99)), "");
  auto server_side = server::ToPlannerKind(static_cast<v1::Planner>(99));
  ASSERT_FALSE(server_side.ok());
  EXPECT_EQ(server_side.status().message(),
            "unknown planner 99 (expected PLANNER_DP_PLUS, PLANNER_DP, PLANNER_SKELETON or "
            "PLANNER_VISIBILITY)");
  EXPECT_EQ(server::FromProtoPlanner(static_cast<v1::Planner>(99)), std::nullopt);
}

}  // namespace
}  // namespace dpnav
