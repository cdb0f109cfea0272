// Unit tests of server/status_mapping: planning outcomes and Abseil codes
// on the wire (the one table from core statuses to grpc::Status).
#include "server/status_mapping.h"

#include "gtest/gtest.h"

namespace dpnav::server {
namespace {

TEST(StatusMapping, PlanningOutcomesAreOkOnTheWire) {
  for (PlanOutcome o :
       {PlanOutcome::kOk, PlanOutcome::kNoPath, PlanOutcome::kStartOccupied,
        PlanOutcome::kGoalOccupied, PlanOutcome::kStartOutsideMap, PlanOutcome::kGoalOutsideMap}) {
    EXPECT_TRUE(OutcomeRpcStatus(o, "x").ok()) << PlanOutcomeName(o);
    EXPECT_FALSE(OutcomeIsRpcError(o));
    EXPECT_EQ(ProtoOutcomeName(ToProtoOutcome(o)), PlanOutcomeName(o));
  }
  EXPECT_EQ(OutcomeRpcStatus(PlanOutcome::kDeadlineExceeded, "late").error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_EQ(OutcomeRpcStatus(PlanOutcome::kCancelled, "c").error_code(),
            grpc::StatusCode::CANCELLED);
  EXPECT_EQ(OutcomeRpcStatus(PlanOutcome::kInvalidArgument, "bad").error_message(), "bad");
  EXPECT_EQ(ToProtoOutcome(PlanOutcome::kInvalidArgument), v1::OUTCOME_INVALID_ARGUMENT);
}

TEST(StatusMapping, AbslCodesKeepCodeAndMessage) {
  const grpc::Status s = ToGrpcStatus(absl::NotFoundError("no map m_1"));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(s.error_message(), "no map m_1");
  EXPECT_EQ(ToGrpcStatus(absl::ResourceExhaustedError("x")).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(ToGrpcStatus(absl::UnauthenticatedError("x")).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::RESOURCE_EXHAUSTED), "RESOURCE_EXHAUSTED");
}

}  // namespace
}  // namespace dpnav::server
