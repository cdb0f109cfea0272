// The remote `plan` command's order flags (--via, --goal-heading, --speed,
// --acceleration, --turning-radius, --start-heading) into a PlanPathRequest, and the order part of
// its answer; the same flags of the remote `render` command into a RenderPathRequest. Plain
// functions; the printing ones write to stdout: call from one thread.
#ifndef DPNAV_CLIENT_CLI_SERVER_PLAN_ORDER_FLAGS_H_
#define DPNAV_CLIENT_CLI_SERVER_PLAN_ORDER_FLAGS_H_

#include "absl/status/status.h"
#include "client/cli/args.h"
#include "dpnav/v1/dpnav.pb.h"
#include "nlohmann/json.hpp"

namespace dpnav::cli {

// INVALID_ARGUMENT naming the flag when a value is malformed.
absl::Status AddOrderFlags(const ParsedFlags& flags, v1::PlanPathRequest* request);

// --via, --turning-radius, --start-heading, --goal-heading, --min-clearance,
// --clearance-weight (parsed as for plan) and --show-clearance;
// INVALID_ARGUMENT naming the flag when a value is malformed (a weight
// outside [0, 1], both clearance flags).
absl::Status AddRenderOrderFlags(const ParsedFlags& flags, v1::RenderPathRequest* request);

// True when the request uses an order field (its answer then gets the order
// lines; a plain plan keeps the `plan-batch` line format).
bool IsOrder(const v1::PlanPathRequest& request);

// "# waypoints reached n, min clearance c at (x, y), eta t s, clearance
// target c" when present;
// with arcs a "# driven length" line and one "arc CX CY R A0 SWEEP" line each.
void PrintOrderSummary(const v1::PlanPathResponse& response);

// "reached", "min_clearance", "headings", "eta_s", "clearance_target" (and with arcs "arcs" as
// [cx, cy, r, start_angle, sweep], "driven_length", "kept_corners") into a
// --json line.
void AddOrderJson(const v1::PlanPathResponse& response, nlohmann::ordered_json* line);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_SERVER_PLAN_ORDER_FLAGS_H_
