#include "core/planning/plan_types.h"

#include "absl/strings/str_cat.h"

namespace dpnav {

absl::string_view PlanOutcomeName(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kOk: return "OK";
    case PlanOutcome::kStartOutsideMap: return "START_OUTSIDE_MAP";
    case PlanOutcome::kGoalOutsideMap: return "GOAL_OUTSIDE_MAP";
    case PlanOutcome::kStartOccupied: return "START_OCCUPIED";
    case PlanOutcome::kGoalOccupied: return "GOAL_OCCUPIED";
    case PlanOutcome::kNoPath: return "NO_PATH";
    case PlanOutcome::kDeadlineExceeded: return "DEADLINE_EXCEEDED";
    case PlanOutcome::kCancelled: return "CANCELLED";
    case PlanOutcome::kInvalidArgument: return "INVALID_ARGUMENT";
    case PlanOutcome::kPlannerUnavailable:
      return "PLANNER_UNAVAILABLE";
  }
  return "UNKNOWN";
}

absl::string_view PlannerKindName(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::kDpPlus: return "dp_plus";
    case PlannerKind::kDp: return "dp";
    case PlannerKind::kSkeleton: return "skeleton";
    case PlannerKind::kVisibility: return "visibility";
  }
  return "unknown";
}

absl::StatusOr<PlannerKind> ParsePlannerKind(absl::string_view name) {
  for (PlannerKind k : {PlannerKind::kDpPlus, PlannerKind::kDp, PlannerKind::kSkeleton,
                        PlannerKind::kVisibility}) {
    if (name == PlannerKindName(k)) return k;
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "unknown planner '", name, "' (expected dp_plus, dp, skeleton or visibility)"));
}

absl::Status OutcomeToStatus(PlanOutcome outcome, absl::string_view message) {
  const std::string text = absl::StrCat(PlanOutcomeName(outcome), ": ", message);
  switch (outcome) {
    case PlanOutcome::kOk: return absl::OkStatus();
    case PlanOutcome::kStartOutsideMap:
    case PlanOutcome::kGoalOutsideMap:
    case PlanOutcome::kInvalidArgument: return absl::InvalidArgumentError(text);
    case PlanOutcome::kStartOccupied:
    case PlanOutcome::kGoalOccupied:
    case PlanOutcome::kNoPath: return absl::FailedPreconditionError(text);
    case PlanOutcome::kDeadlineExceeded: return absl::DeadlineExceededError(text);
    case PlanOutcome::kCancelled: return absl::CancelledError(text);
    case PlanOutcome::kPlannerUnavailable:
      return absl::FailedPreconditionError(text);
  }
  return absl::UnknownError(text);
}

}  // namespace dpnav
