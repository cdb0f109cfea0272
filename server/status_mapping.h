// The one table that turns dpnav's outcomes and absl::Status values into what
// goes on the wire: gRPC status codes for request-level faults and the
// dpnav.v1.PlanOutcome enum for planning outcomes; beside it the table of
// planner kinds and their dpnav.v1.Planner values. Every RPC handler answers
// through these functions, so the README's status table is this file.
//
// Pure functions of their arguments: thread-safe.
#ifndef DPNAV_SERVER_STATUS_MAPPING_H_
#define DPNAV_SERVER_STATUS_MAPPING_H_

#include <optional>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "core/fleet/fleet.h"
#include "core/planning/plan_types.h"
#include "dpnav/v1/dpnav.pb.h"
#include "grpcpp/support/status.h"

namespace dpnav::server {

// absl::Status -> grpc::Status with the same code and message.
grpc::Status ToGrpcStatus(const absl::Status& status);

// A core planning outcome as the proto enum.
v1::PlanOutcome ToProtoOutcome(PlanOutcome outcome);

// The request-level status of a single planning call that ended in `outcome`:
// OK for planning outcomes (OK, START_/GOAL_OUTSIDE_MAP, START_/GOAL_OCCUPIED,
// NO_PATH: the caller reads the enum), DEADLINE_EXCEEDED, CANCELLED,
// INVALID_ARGUMENT or FAILED_PRECONDITION (PLANNER_UNAVAILABLE) for the
// outcomes that are really faults of the call.
grpc::Status OutcomeRpcStatus(PlanOutcome outcome, absl::string_view message);

// True when `outcome` is reported as a gRPC error rather than in the enum.
bool OutcomeIsRpcError(PlanOutcome outcome);

// A fleet robot's outcome as the proto enum (PlanFleet answers every robot's
// outcome in the response; only a cancelled call is an RPC error).
v1::FleetOutcome ToProtoFleetOutcome(RobotOutcome outcome);

// The planner kinds on the wire: PLANNER_UNSPECIFIED is the default planner
// (dp_plus); nullopt for a number no planner has.
v1::Planner ToProtoPlanner(PlannerKind kind);
std::optional<PlannerKind> FromProtoPlanner(v1::Planner planner);

// "OK", "INVALID_ARGUMENT", ... (the canonical code names, for logs and
// metric labels).
absl::string_view GrpcCodeName(grpc::StatusCode code);

// "OK", "NO_PATH", ... (PlanOutcome without the OUTCOME_ prefix).
absl::string_view ProtoOutcomeName(v1::PlanOutcome outcome);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_STATUS_MAPPING_H_
