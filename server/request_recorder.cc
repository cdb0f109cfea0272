#include "server/request_recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "dpnav/v1/record.pb.h"
#include "spdlog/spdlog.h"

namespace dpnav::server {

absl::StatusOr<std::unique_ptr<RequestRecorder>> RequestRecorder::Open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--record: cannot open ", path, ": ", std::strerror(errno)));
  }
  return std::unique_ptr<RequestRecorder>(new RequestRecorder(fd));
}

RequestRecorder::~RequestRecorder() {
  absl::MutexLock lock(&mu_);
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void RequestRecorder::Record(const v1::PlanPathRequest& request, absl::Time arrival) {
  v1::RecordedRequest r;
  r.set_arrival_unix_nanos(absl::ToUnixNanos(arrival));
  *r.mutable_plan_path() = request;
  Append(r.SerializeAsString());
}

void RequestRecorder::Record(const v1::PlanPathsRequest& request, absl::Time arrival) {
  v1::RecordedRequest r;
  r.set_arrival_unix_nanos(absl::ToUnixNanos(arrival));
  *r.mutable_plan_paths() = request;
  Append(r.SerializeAsString());
}

void RequestRecorder::Append(const std::string& message) {
  std::string record;
  record.reserve(message.size() + 10);
  uint64_t n = message.size();
  while (n >= 0x80) {
    record.push_back(static_cast<char>((n & 0x7f) | 0x80));
    n >>= 7;
  }
  record.push_back(static_cast<char>(n));
  record += message;
  absl::MutexLock lock(&mu_);
  if (fd_ < 0 || failed_) return;
  // One write() per record: with O_APPEND the record lands whole and in order.
  const char* p = record.data();
  size_t left = record.size();
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      spdlog::error("--record: write failed ({}); recording stops", std::strerror(errno));
      failed_ = true;
      return;
    }
    p += w;
    left -= static_cast<size_t>(w);
  }
  ++records_;
}

uint64_t RequestRecorder::records() const {
  absl::MutexLock lock(&mu_);
  return records_;
}

}  // namespace dpnav::server
