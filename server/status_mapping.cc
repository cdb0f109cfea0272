#include "server/status_mapping.h"

#include <optional>
#include <string>

namespace dpnav::server {
namespace {

struct OutcomeRow {
  PlanOutcome core;
  v1::PlanOutcome proto;
  grpc::StatusCode rpc;  // OK: reported in the enum only.
};

// THE table (README "Status codes").
constexpr OutcomeRow kOutcomes[] = {
    {PlanOutcome::kOk, v1::OUTCOME_OK, grpc::StatusCode::OK},
    {PlanOutcome::kStartOutsideMap, v1::OUTCOME_START_OUTSIDE_MAP, grpc::StatusCode::OK},
    {PlanOutcome::kGoalOutsideMap, v1::OUTCOME_GOAL_OUTSIDE_MAP, grpc::StatusCode::OK},
    {PlanOutcome::kStartOccupied, v1::OUTCOME_START_OCCUPIED, grpc::StatusCode::OK},
    {PlanOutcome::kGoalOccupied, v1::OUTCOME_GOAL_OCCUPIED, grpc::StatusCode::OK},
    {PlanOutcome::kNoPath, v1::OUTCOME_NO_PATH, grpc::StatusCode::OK},
    {PlanOutcome::kDeadlineExceeded, v1::OUTCOME_DEADLINE_EXCEEDED,
     grpc::StatusCode::DEADLINE_EXCEEDED},
    {PlanOutcome::kCancelled, v1::OUTCOME_CANCELLED, grpc::StatusCode::CANCELLED},
    {PlanOutcome::kInvalidArgument, v1::OUTCOME_INVALID_ARGUMENT,
     grpc::StatusCode::INVALID_ARGUMENT},
    // Retrying the same planner cannot help; the map is fine for others.
    {PlanOutcome::kPlannerUnavailable, v1::OUTCOME_PLANNER_UNAVAILABLE,
     grpc::StatusCode::FAILED_PRECONDITION},
};

const OutcomeRow* FindRow(PlanOutcome outcome) {
  for (const OutcomeRow& row : kOutcomes) {
    if (row.core == outcome) return &row;
  }
  return nullptr;
}

// Planner kinds on the wire; one row per core planner (planner_registry.h).
struct PlannerRow {
  PlannerKind core;
  v1::Planner proto;
};
constexpr PlannerRow kPlanners[] = {
    {PlannerKind::kDpPlus, v1::PLANNER_DP_PLUS},
    {PlannerKind::kDp, v1::PLANNER_DP},
    {PlannerKind::kSkeleton, v1::PLANNER_SKELETON},
    {PlannerKind::kVisibility, v1::PLANNER_VISIBILITY},
};

grpc::StatusCode FromAbslCode(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kOk:
      return grpc::StatusCode::OK;
    case absl::StatusCode::kCancelled:
      return grpc::StatusCode::CANCELLED;
    case absl::StatusCode::kUnknown:
      return grpc::StatusCode::UNKNOWN;
    case absl::StatusCode::kInvalidArgument:
      return grpc::StatusCode::INVALID_ARGUMENT;
    case absl::StatusCode::kDeadlineExceeded:
      return grpc::StatusCode::DEADLINE_EXCEEDED;
    case absl::StatusCode::kNotFound:
      return grpc::StatusCode::NOT_FOUND;
    case absl::StatusCode::kAlreadyExists:
      return grpc::StatusCode::ALREADY_EXISTS;
    case absl::StatusCode::kPermissionDenied:
      return grpc::StatusCode::PERMISSION_DENIED;
    case absl::StatusCode::kResourceExhausted:
      return grpc::StatusCode::RESOURCE_EXHAUSTED;
    case absl::StatusCode::kFailedPrecondition:
      return grpc::StatusCode::FAILED_PRECONDITION;
    case absl::StatusCode::kAborted:
      return grpc::StatusCode::ABORTED;
    case absl::StatusCode::kOutOfRange:
      return grpc::StatusCode::OUT_OF_RANGE;
    case absl::StatusCode::kUnimplemented:
      return grpc::StatusCode::UNIMPLEMENTED;
    case absl::StatusCode::kInternal:
      return grpc::StatusCode::INTERNAL;
    case absl::StatusCode::kUnavailable:
      return grpc::StatusCode::UNAVAILABLE;
    case absl::StatusCode::kDataLoss:
      return grpc::StatusCode::DATA_LOSS;
    case absl::StatusCode::kUnauthenticated:
      return grpc::StatusCode::UNAUTHENTICATED;
    default:
      return grpc::StatusCode::UNKNOWN;
  }
}

}  // namespace

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(FromAbslCode(status.code()), std::string(status.message()));
}

v1::PlanOutcome ToProtoOutcome(PlanOutcome outcome) {
  const OutcomeRow* row = FindRow(outcome);
  return row ? row->proto : v1::OUTCOME_UNSPECIFIED;
}

bool OutcomeIsRpcError(PlanOutcome outcome) {
  const OutcomeRow* row = FindRow(outcome);
  return row == nullptr || row->rpc != grpc::StatusCode::OK;
}

grpc::Status OutcomeRpcStatus(PlanOutcome outcome, absl::string_view message) {
  const OutcomeRow* row = FindRow(outcome);
  if (row == nullptr) return grpc::Status(grpc::StatusCode::INTERNAL, "unknown planning outcome");
  if (row->rpc == grpc::StatusCode::OK) return grpc::Status::OK;
  return grpc::Status(row->rpc, std::string(message));
}

namespace {

struct FleetOutcomeRow {
  RobotOutcome core;
  v1::FleetOutcome proto;
};

constexpr FleetOutcomeRow kFleetOutcomes[] = {
    {RobotOutcome::kOk, v1::FLEET_OUTCOME_OK},
    {RobotOutcome::kInvalidArgument, v1::FLEET_OUTCOME_INVALID_ARGUMENT},
    {RobotOutcome::kStartOutsideMap, v1::FLEET_OUTCOME_START_OUTSIDE_MAP},
    {RobotOutcome::kGoalOutsideMap, v1::FLEET_OUTCOME_GOAL_OUTSIDE_MAP},
    {RobotOutcome::kStartOccupied, v1::FLEET_OUTCOME_START_OCCUPIED},
    {RobotOutcome::kGoalOccupied, v1::FLEET_OUTCOME_GOAL_OCCUPIED},
    {RobotOutcome::kNoPath, v1::FLEET_OUTCOME_NO_PATH},
    {RobotOutcome::kNoConflictFreePath, v1::FLEET_OUTCOME_NO_CONFLICT_FREE_PATH},
    {RobotOutcome::kNotPlanned, v1::FLEET_OUTCOME_NOT_PLANNED},
    {RobotOutcome::kDeadlineExceeded, v1::FLEET_OUTCOME_DEADLINE_EXCEEDED},
    {RobotOutcome::kCancelled, v1::FLEET_OUTCOME_CANCELLED},
};

}  // namespace

v1::FleetOutcome ToProtoFleetOutcome(RobotOutcome outcome) {
  for (const FleetOutcomeRow& row : kFleetOutcomes) {
    if (row.core == outcome) return row.proto;
  }
  return v1::FLEET_OUTCOME_UNSPECIFIED;
}

v1::Planner ToProtoPlanner(PlannerKind kind) {
  for (const PlannerRow& row : kPlanners) {
    if (row.core == kind) return row.proto;
  }
  return v1::PLANNER_UNSPECIFIED;
}

std::optional<PlannerKind> FromProtoPlanner(v1::Planner planner) {
  if (planner == v1::PLANNER_UNSPECIFIED) return PlanRequest().planner;
  for (const PlannerRow& row : kPlanners) {
    if (row.proto == planner) return row.core;
  }
  return std::nullopt;
}

absl::string_view GrpcCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::UNKNOWN:
      return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED:
      return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS:
      return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "UNAUTHENTICATED";
    default:
      return "UNKNOWN";
  }
}

absl::string_view ProtoOutcomeName(v1::PlanOutcome outcome) {
  switch (outcome) {
    case v1::OUTCOME_OK:
      return "OK";
    case v1::OUTCOME_START_OUTSIDE_MAP:
      return "START_OUTSIDE_MAP";
    case v1::OUTCOME_GOAL_OUTSIDE_MAP:
      return "GOAL_OUTSIDE_MAP";
    case v1::OUTCOME_START_OCCUPIED:
      return "START_OCCUPIED";
    case v1::OUTCOME_GOAL_OCCUPIED:
      return "GOAL_OCCUPIED";
    case v1::OUTCOME_NO_PATH:
      return "NO_PATH";
    case v1::OUTCOME_DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case v1::OUTCOME_CANCELLED:
      return "CANCELLED";
    case v1::OUTCOME_INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case v1::OUTCOME_PLANNER_UNAVAILABLE:
      return "PLANNER_UNAVAILABLE";
    default:
      return "UNSPECIFIED";
  }
}

}  // namespace dpnav::server
