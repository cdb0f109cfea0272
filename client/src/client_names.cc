// Names of the client's enums: planners (from dpnav.v1.Planner's
// descriptor, so the client needs no table of its own), plan outcomes and
// health states (see client.h).
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "dpnav/client.h"
#include "google/protobuf/descriptor.h"

namespace dpnav {

const char* HealthStatusName(HealthStatus status) {
  switch (status) {
    case HealthStatus::kServing:
      return "SERVING";
    case HealthStatus::kNotServing:
      return "NOT_SERVING";
    case HealthStatus::kServiceUnknown:
      return "SERVICE_UNKNOWN";
    case HealthStatus::kUnknown:
      break;
  }
  return "UNKNOWN";
}

// The client's one planner table: dpnav.v1.Planner's values themselves,
// PLANNER_DP_PLUS <-> "dp_plus" (the client library does not link core).
std::string PlannerName(v1::Planner planner) {
  const google::protobuf::EnumValueDescriptor* value =
      v1::Planner_descriptor()->FindValueByNumber(planner);
  if (value == nullptr || planner == v1::PLANNER_UNSPECIFIED) return "";
  return absl::AsciiStrToLower(absl::StripPrefix(value->name(), "PLANNER_"));
}

absl::StatusOr<v1::Planner> PlannerFromName(const std::string& name) {
  const google::protobuf::EnumDescriptor* planners = v1::Planner_descriptor();
  std::vector<std::string> names;
  for (int k = 0; k < planners->value_count(); ++k) {
    const auto planner = static_cast<v1::Planner>(planners->value(k)->number());
    if (planner == v1::PLANNER_UNSPECIFIED) continue;
    if (PlannerName(planner) == name) return planner;
    names.push_back(PlannerName(planner));
  }
  std::string expected = names.empty() ? "" : names.back();
  if (names.size() > 1) {
    names.pop_back();
    expected = absl::StrCat(absl::StrJoin(names, ", "), " or ", expected);
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown planner '", name, "' (expected ", expected, ")"));
}

std::string OutcomeName(v1::PlanOutcome outcome) {
  std::string name = v1::PlanOutcome_Name(outcome);
  if (name.rfind("OUTCOME_", 0) == 0) name = name.substr(8);
  return name.empty() ? absl::StrCat("OUTCOME_", static_cast<int>(outcome)) : name;
}

}  // namespace dpnav
