// A byte-count flag type: "1073741824", "512M", "512Mi", "2G", "64k" (k/M/G/T
// are powers of 1000, Ki/Mi/Gi/Ti powers of 1024). Plain value: thread-compatible.
#ifndef DPNAV_SERVER_BYTE_SIZE_H_
#define DPNAV_SERVER_BYTE_SIZE_H_

#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace dpnav::server {

struct ByteSize {
  uint64_t bytes = 0;
};

bool ParseByteSize(absl::string_view text, uint64_t* bytes);

// absl flags hooks.
bool AbslParseFlag(absl::string_view text, ByteSize* size, std::string* error);
std::string AbslUnparseFlag(const ByteSize& size);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_BYTE_SIZE_H_
