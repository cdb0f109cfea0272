// grpc.reflection.v1.ServerReflection, served beside the v1alpha service of
// gRPC's reflection plugin (Debian's gRPC 1.51 ships v1alpha only, and
// current grpcurl asks for v1 first). Answers from the process's generated
// descriptor pool, so it describes every proto linked into the server.
//
// Thread-safe: the service holds only the immutable list of service names;
// each stream's reactor handles one request at a time and never blocks.
#ifndef DPNAV_SERVER_REFLECTION_V1_H_
#define DPNAV_SERVER_REFLECTION_V1_H_

#include <string>
#include <vector>

#include "grpc/reflection/v1/reflection.grpc.pb.h"

namespace dpnav::server {

class ReflectionV1Service final : public grpc::reflection::v1::ServerReflection::CallbackService {
 public:
  // `services`: the fully qualified names list_services reports.
  explicit ReflectionV1Service(std::vector<std::string> services)
      : services_(std::move(services)) {}

  grpc::ServerBidiReactor<grpc::reflection::v1::ServerReflectionRequest,
                          grpc::reflection::v1::ServerReflectionResponse>*
  ServerReflectionInfo(grpc::CallbackServerContext* context) override;

  // One request's answer (exposed for tests).
  void Answer(const grpc::reflection::v1::ServerReflectionRequest& request,
              grpc::reflection::v1::ServerReflectionResponse* response) const;

 private:
  const std::vector<std::string> services_;
};

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_REFLECTION_V1_H_
