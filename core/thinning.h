// Zhang-Suen thinning of a binary raster into a one-pixel-wide skeleton
// (paper III.1, Fig. 3). Pure functions: thread-safe.
#ifndef DPNAV_CORE_THINNING_H_
#define DPNAV_CORE_THINNING_H_

#include <cstdint>
#include <vector>

#include "core/stop_condition.h"

namespace dpnav {

struct ThinningStats {
  int iterations = 0;       // Full sub-iteration pairs.
  uint64_t pixels_visited = 0;
};

// Thins `image` (width * height, row-major, nonzero = foreground) in place;
// afterwards foreground pixels are the skeleton. Pixels outside the image
// count as background. Returns false if `stop` fired (image then partial).
bool ThinZhangSuen(std::vector<uint8_t>* image, int width, int height,
                   ThinningStats* stats = nullptr, const StopCondition& stop = {});

}  // namespace dpnav

#endif  // DPNAV_CORE_THINNING_H_
