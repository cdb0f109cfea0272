// The options a dpnav::Client is made from: the service config (gRPC's
// retry policy and load balancing) and the TLS files (see client.h).
#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "dpnav/client.h"

namespace dpnav {
namespace {

constexpr char kServiceName[] = "dpnav.v1.PathPlanner";

// The methods gRPC may retry (kRetryableCodes): all but DeleteMap (deleting
// twice would turn a success into NOT_FOUND).
constexpr const char* kIdempotentMethods[] = {"PlanPath", "PlanPaths",  "ValidatePath",
                                              "GetMap",   "ListMaps",   "RegisterMap",
                                              "Ping",     "RenderPath", "PlanFleet"};

// UNAVAILABLE: no server, or one starting or going away. CANCELLED from the
// server: a call that reached a server as it shut down but was never handed
// to a handler is ended with CANCELLED by gRPC core (grpc/grpc#41785), and
// calls still running past the shutdown grace are cancelled too. gRPC never
// retries a call the client itself cancelled or whose deadline passed, so
// this retries only what the server gave up on. RESOURCE_EXHAUSTED: a
// replica whose queue is full refuses at once and says how long to wait
// (grpc-retry-pushback-ms), and the next attempt is a fresh round-robin pick,
// so load moving off a lost replica costs no call. Limits a request breaks
// come with a negative pushback, which tells gRPC not to retry them.
constexpr char kRetryableCodes[] = R"(["UNAVAILABLE", "CANCELLED", "RESOURCE_EXHAUSTED"])";

std::string JsonDuration(absl::Duration d) {
  return absl::StrFormat("%.3fs", std::max(0.001, absl::ToDoubleSeconds(d)));
}

absl::StatusOr<std::string> ReadPem(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read PEM file ", path));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (buffer.str().empty()) return absl::InvalidArgumentError(absl::StrCat(path, " is empty"));
  return buffer.str();
}

}  // namespace

absl::StatusOr<TlsOptions> TlsOptions::FromFiles(const std::string& root_ca_path,
                                                 const std::string& client_cert_path,
                                                 const std::string& client_key_path) {
  TlsOptions tls;
  tls.enabled = true;
  if (!root_ca_path.empty()) {
    auto pem = ReadPem(root_ca_path);
    if (!pem.ok()) return pem.status();
    tls.root_ca_pem = *std::move(pem);
  }
  if (!client_cert_path.empty()) {
    auto pem = ReadPem(client_cert_path);
    if (!pem.ok()) return pem.status();
    tls.client_cert_pem = *std::move(pem);
  }
  if (!client_key_path.empty()) {
    auto pem = ReadPem(client_key_path);
    if (!pem.ok()) return pem.status();
    tls.client_key_pem = *std::move(pem);
  }
  return tls;
}

std::string ServiceConfigJson(const ClientOptions& options) {
  std::vector<std::string> names;
  for (const char* method : kIdempotentMethods) {
    names.push_back(absl::StrFormat(R"({"service": "%s", "method": "%s"})", kServiceName, method));
  }
  std::string method_config;
  if (options.retry.max_attempts > 1) {
    method_config = absl::StrFormat(
        R"({"name": [%s], "retryPolicy": {"maxAttempts": %d, "initialBackoff": "%s", )"
        R"("maxBackoff": "%s", "backoffMultiplier": %g, "retryableStatusCodes": %s}})",
        absl::StrJoin(names, ", "), std::min(options.retry.max_attempts, 5),
        JsonDuration(options.retry.initial_backoff), JsonDuration(options.retry.max_backoff),
        options.retry.backoff_multiplier, kRetryableCodes);
  }
  return absl::StrFormat(R"({"loadBalancingConfig": [{"%s": {}}], "methodConfig": [%s]})",
                         options.lb_policy, method_config);
}

}  // namespace dpnav
