// The thinning image part-way through Zhang-Suen (paper Fig. 3 b, c), for
// pictures. Runs core/thinning.h's ThinZhangSuen on a copy and stops it after
// N iterations through its StopCondition, which ThinZhangSuen polls once
// before every sub-iteration (two per iteration). Thread-safe (pure).
#ifndef DPNAV_CORE_RENDER_RENDER_THINNING_H_
#define DPNAV_CORE_RENDER_RENDER_THINNING_H_

#include "absl/status/statusor.h"
#include "core/planning/raster.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

struct ThinningSnapshot {
  Raster image;           // Same lattice as the input; free = 1 where still foreground.
  int iterations = 0;     // Zhang-Suen iterations done (sub-iteration pairs).
  bool finished = false;  // Thinning ran to the end (with its clean-up).
};

// `free` after `iterations` Zhang-Suen iterations (0 = the input itself);
// iterations < 0 thins to the end. Fewer are done when thinning ends sooner.
// DEADLINE_EXCEEDED / CANCELLED when `stop` fires.
absl::StatusOr<ThinningSnapshot> ThinningAfter(const Raster& free, int iterations,
                                               const StopCondition& stop = {});

}  // namespace dpnav

#endif  // DPNAV_CORE_RENDER_RENDER_THINNING_H_
