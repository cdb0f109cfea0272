// The optional bearer token (`--auth-token`) that RPCs carry as
// `authorization: Bearer <token>` metadata. The mutating RPCs (RegisterMap,
// DeleteMap) always need it when it is set; the others too with
// `--auth-all-rpcs` (PlannerService::Admit decides which).
//
// Immutable after construction: thread-safe.
#ifndef DPNAV_SERVER_BEARER_AUTH_H_
#define DPNAV_SERVER_BEARER_AUTH_H_

#include <string>

#include "grpcpp/server_context.h"
#include "grpcpp/support/status.h"

namespace dpnav::server {

class BearerAuth {
 public:
  // An empty token disables the check.
  explicit BearerAuth(std::string token) : token_(std::move(token)) {}

  bool enabled() const { return !token_.empty(); }
  // OK, or UNAUTHENTICATED with a message saying what was wrong.
  grpc::Status Check(const grpc::ServerContextBase& context) const;

 private:
  std::string token_;
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_BEARER_AUTH_H_
