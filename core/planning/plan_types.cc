#include "core/planning/plan_types.h"

#include <string>

#include "absl/strings/str_cat.h"
#include "core/planning/planner_registry.h"

namespace dpnav {

absl::string_view PlanOutcomeName(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kOk:
      return "OK";
    case PlanOutcome::kStartOutsideMap:
      return "START_OUTSIDE_MAP";
    case PlanOutcome::kGoalOutsideMap:
      return "GOAL_OUTSIDE_MAP";
    case PlanOutcome::kStartOccupied:
      return "START_OCCUPIED";
    case PlanOutcome::kGoalOccupied:
      return "GOAL_OCCUPIED";
    case PlanOutcome::kNoPath:
      return "NO_PATH";
    case PlanOutcome::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
    case PlanOutcome::kCancelled:
      return "CANCELLED";
    case PlanOutcome::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case PlanOutcome::kPlannerUnavailable:
      return "PLANNER_UNAVAILABLE";
  }
  return "UNKNOWN";
}

absl::string_view PlannerKindName(PlannerKind kind) { return GetPlannerInfo(kind).name; }

absl::StatusOr<PlannerKind> ParsePlannerKind(absl::string_view name) {
  if (const PlannerInfo* p = FindPlannerByName(name)) return p->kind;
  std::string expected;
  const absl::Span<const PlannerInfo> all = AllPlanners();
  for (size_t k = 0; k < all.size(); ++k) {
    absl::StrAppend(&expected, k == 0 ? "" : k + 1 == all.size() ? " or " : ", ", all[k].name);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown planner '", name, "' (expected ", expected, ")"));
}

absl::Status OutcomeToStatus(PlanOutcome outcome, absl::string_view message) {
  const std::string text = absl::StrCat(PlanOutcomeName(outcome), ": ", message);
  switch (outcome) {
    case PlanOutcome::kOk:
      return absl::OkStatus();
    case PlanOutcome::kStartOutsideMap:
    case PlanOutcome::kGoalOutsideMap:
    case PlanOutcome::kInvalidArgument:
      return absl::InvalidArgumentError(text);
    case PlanOutcome::kStartOccupied:
    case PlanOutcome::kGoalOccupied:
    case PlanOutcome::kNoPath:
      return absl::FailedPreconditionError(text);
    case PlanOutcome::kDeadlineExceeded:
      return absl::DeadlineExceededError(text);
    case PlanOutcome::kCancelled:
      return absl::CancelledError(text);
    case PlanOutcome::kPlannerUnavailable:
      return absl::FailedPreconditionError(text);
  }
  return absl::UnknownError(text);
}

}  // namespace dpnav
