// The optional bearer token (`--auth-token`) that mutating RPCs
// (RegisterMap, DeleteMap) must carry as `authorization: Bearer <token>`
// metadata. Read-only and planning RPCs do not need it.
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
