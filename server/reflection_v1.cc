#include "server/reflection_v1.h"

#include <set>

#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"

namespace dpnav::server {
namespace {

namespace pb = google::protobuf;
namespace rv1 = grpc::reflection::v1;

// `file` and every file it imports, each once, dependencies first.
void AddFileWithDependencies(const pb::FileDescriptor* file, std::set<std::string>* seen,
                             rv1::FileDescriptorResponse* out) {
  if (!seen->insert(file->name()).second) return;
  for (int k = 0; k < file->dependency_count(); ++k) {
    AddFileWithDependencies(file->dependency(k), seen, out);
  }
  pb::FileDescriptorProto proto;
  file->CopyTo(&proto);
  proto.SerializeToString(out->add_file_descriptor_proto());
}

void Error(grpc::StatusCode code, std::string message, rv1::ServerReflectionResponse* out) {
  rv1::ErrorResponse* e = out->mutable_error_response();
  e->set_error_code(static_cast<int32_t>(code));
  e->set_error_message(std::move(message));
}

void FileResponse(const pb::FileDescriptor* file, rv1::ServerReflectionResponse* out) {
  std::set<std::string> seen;
  AddFileWithDependencies(file, &seen, out->mutable_file_descriptor_response());
}

class Reactor final
    : public grpc::ServerBidiReactor<rv1::ServerReflectionRequest, rv1::ServerReflectionResponse> {
 public:
  explicit Reactor(const ReflectionV1Service* service) : service_(service) { StartRead(&request_); }

  void OnReadDone(bool ok) override {
    if (!ok) {  // The client closed its side (or the call broke).
      Finish(grpc::Status::OK);
      return;
    }
    response_.Clear();
    service_->Answer(request_, &response_);
    StartWrite(&response_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::UNKNOWN, "reflection: write failed"));
      return;
    }
    StartRead(&request_);
  }

  void OnDone() override { delete this; }

 private:
  const ReflectionV1Service* const service_;
  rv1::ServerReflectionRequest request_;
  rv1::ServerReflectionResponse response_;
};

}  // namespace

grpc::ServerBidiReactor<rv1::ServerReflectionRequest, rv1::ServerReflectionResponse>*
ReflectionV1Service::ServerReflectionInfo(grpc::CallbackServerContext* /*context*/) {
  return new Reactor(this);
}

void ReflectionV1Service::Answer(const rv1::ServerReflectionRequest& request,
                                 rv1::ServerReflectionResponse* response) const {
  const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
  response->set_valid_host(request.host());
  *response->mutable_original_request() = request;
  switch (request.message_request_case()) {
    case rv1::ServerReflectionRequest::kFileByFilename: {
      const pb::FileDescriptor* file = pool->FindFileByName(request.file_by_filename());
      if (file == nullptr) return Error(grpc::StatusCode::NOT_FOUND, "file not found", response);
      return FileResponse(file, response);
    }
    case rv1::ServerReflectionRequest::kFileContainingSymbol: {
      const pb::FileDescriptor* file =
          pool->FindFileContainingSymbol(request.file_containing_symbol());
      if (file == nullptr) return Error(grpc::StatusCode::NOT_FOUND, "symbol not found", response);
      return FileResponse(file, response);
    }
    case rv1::ServerReflectionRequest::kFileContainingExtension: {
      const rv1::ExtensionRequest& ext = request.file_containing_extension();
      const pb::Descriptor* type = pool->FindMessageTypeByName(ext.containing_type());
      const pb::FieldDescriptor* field =
          type == nullptr ? nullptr : pool->FindExtensionByNumber(type, ext.extension_number());
      if (field == nullptr) {
        return Error(grpc::StatusCode::NOT_FOUND, "extension not found", response);
      }
      return FileResponse(field->file(), response);
    }
    case rv1::ServerReflectionRequest::kAllExtensionNumbersOfType: {
      const pb::Descriptor* type =
          pool->FindMessageTypeByName(request.all_extension_numbers_of_type());
      if (type == nullptr) return Error(grpc::StatusCode::NOT_FOUND, "type not found", response);
      std::vector<const pb::FieldDescriptor*> extensions;
      pool->FindAllExtensions(type, &extensions);
      rv1::ExtensionNumberResponse* out = response->mutable_all_extension_numbers_response();
      out->set_base_type_name(type->full_name());
      for (const pb::FieldDescriptor* f : extensions) out->add_extension_number(f->number());
      return;
    }
    case rv1::ServerReflectionRequest::kListServices: {
      rv1::ListServiceResponse* out = response->mutable_list_services_response();
      for (const std::string& name : services_) out->add_service()->set_name(name);
      return;
    }
    default:
      return Error(grpc::StatusCode::UNIMPLEMENTED, "unknown reflection request", response);
  }
}

}  // namespace dpnav::server
