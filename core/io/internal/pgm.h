// A strict reader of binary (P5) and ASCII (P2) PGM images, 8 and 16 bit.
// Used by the ROS map reader. Pure functions: thread-safe.
#ifndef DPNAV_CORE_IO_INTERNAL_PGM_H_
#define DPNAV_CORE_IO_INTERNAL_PGM_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace dpnav::io_internal {

struct PgmImage {
  int width = 0;
  int height = 0;
  int maxval = 0;                // 1..65535.
  std::vector<uint16_t> pixels;  // width * height, row-major, row 0 = top.
};

// Header: magic, width, height, maxval separated by whitespace, `#` comments
// allowed between the tokens. P5 data: one byte per pixel when maxval < 256,
// else two bytes big-endian, starting after exactly one whitespace byte;
// trailing bytes are ignored. P2 data: whitespace-separated decimal values.
// Errors: INVALID_ARGUMENT (bad magic, sizes, maxval, truncated data, values
// above maxval), RESOURCE_EXHAUSTED when width * height > max_pixels (checked
// before anything is allocated).
absl::StatusOr<PgmImage> ParsePgm(absl::string_view bytes, int64_t max_pixels);

}  // namespace dpnav::io_internal

#endif  // DPNAV_CORE_IO_INTERNAL_PGM_H_
