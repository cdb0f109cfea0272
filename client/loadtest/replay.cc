// Reading and writing length-delimited RecordedRequest files.
#include "client/loadtest/replay.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl.h"

namespace dpnav::loadtest {
namespace {

namespace pbio = google::protobuf::io;

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

}  // namespace

absl::StatusOr<Replay> ReadReplay(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    const int err = errno;
    std::string why = absl::StrCat("cannot open replay file ", path, ": ", std::strerror(err));
    return err == ENOENT ? absl::NotFoundError(why) : absl::PermissionDeniedError(why);
  }
  pbio::FileInputStream file(fd.get());
  Replay replay;
  for (size_t index = 0;; ++index) {
    // A fresh CodedInputStream per record keeps its byte limit per record.
    pbio::CodedInputStream in(&file);
    const void* data = nullptr;
    int available = 0;
    if (!in.GetDirectBufferPointer(&data, &available)) {
      if (file.GetErrno() != 0) {
        return absl::DataLossError(
            absl::StrCat("error reading ", path, ": ", std::strerror(file.GetErrno())));
      }
      break;  // A clean end between records.
    }
    uint32_t size = 0;
    if (!in.ReadVarint32(&size)) {
      // A size cut short by the end of the file is a torn last record (a
      // recording server was killed mid-write); anything else is damage.
      if (!in.GetDirectBufferPointer(&data, &available)) {
        replay.torn_tail = true;
        break;
      }
      return absl::InvalidArgumentError(absl::StrCat(path, ": record ", index, ": malformed size"));
    }
    if (size > kMaxRecordBytes) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": record ", index, " claims ", size,
                                                     " bytes (limit ", kMaxRecordBytes, ")"));
    }
    if (index >= kMaxRecords) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ": more than ", kMaxRecords, " records"));
    }
    in.SetTotalBytesLimit(static_cast<int>(size) + 16);
    std::string bytes;
    if (!in.ReadString(&bytes, static_cast<int>(size))) {
      if (file.GetErrno() != 0) {
        return absl::DataLossError(
            absl::StrCat("error reading ", path, ": ", std::strerror(file.GetErrno())));
      }
      replay.torn_tail = true;  // The file ends inside the last record.
      break;
    }
    v1::RecordedRequest record;
    if (!record.ParseFromString(bytes)) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": record ", index, " is malformed"));
    }
    if (record.has_register_map()) {
      replay.maps.push_back(std::move(*record.mutable_register_map()));
    }
    ReplayRequest request;
    request.arrival_unix_nanos = record.arrival_unix_nanos();
    const int current_map = static_cast<int>(replay.maps.size()) - 1;
    switch (record.request_case()) {
      case v1::RecordedRequest::kPlanPath:
        request.plan_path =
            std::make_shared<v1::PlanPathRequest>(std::move(*record.mutable_plan_path()));
        if (request.plan_path->map_id().empty()) request.map_index = current_map;
        break;
      case v1::RecordedRequest::kPlanPaths:
        request.plan_paths =
            std::make_shared<v1::PlanPathsRequest>(std::move(*record.mutable_plan_paths()));
        if (request.plan_paths->map_id().empty()) request.map_index = current_map;
        break;
      default:
        continue;  // A header only (or a record kind this version does not know).
    }
    replay.requests.push_back(std::move(request));
  }
  return replay;
}

absl::Status WriteReplay(const std::string& path, const std::vector<v1::RecordedRequest>& records) {
  const std::string tmp = path + ".tmp";
  Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot create ", tmp, ": ", std::strerror(errno)));
  }
  {
    pbio::FileOutputStream file(fd.get());
    {
      pbio::CodedOutputStream out(&file);
      for (const auto& record : records) {
        out.WriteVarint32(static_cast<uint32_t>(record.ByteSizeLong()));
        if (!record.SerializeToCodedStream(&out)) {
          return absl::InternalError(absl::StrCat("cannot serialize a record to ", tmp));
        }
      }
      if (out.HadError()) {
        return absl::DataLossError(absl::StrCat("error writing ", tmp));
      }
    }
    if (!file.Flush()) {
      return absl::DataLossError(
          absl::StrCat("error writing ", tmp, ": ", std::strerror(file.GetErrno())));
    }
  }
  if (::close(fd.release()) != 0) {
    return absl::DataLossError(absl::StrCat("error closing ", tmp, ": ", std::strerror(errno)));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return absl::DataLossError(absl::StrCat("cannot rename ", tmp, " to ", path));
  return absl::OkStatus();
}

void BindMapId(Replay* replay, int map_index, const std::string& map_id) {
  for (ReplayRequest& r : replay->requests) {
    if (r.map_index != map_index) continue;
    if (r.plan_path) r.plan_path->set_map_id(map_id);
    if (r.plan_paths) r.plan_paths->set_map_id(map_id);
  }
}

}  // namespace dpnav::loadtest
