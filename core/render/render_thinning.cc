#include "core/render/render_thinning.h"

#include <cstdint>
#include <memory>

#include "core/planning/thinning.h"

namespace dpnav {

absl::StatusOr<ThinningSnapshot> ThinningAfter(const Raster& free, int iterations,
                                               const StopCondition& stop) {
  if (free.width < 0 || free.height < 0 ||
      free.free.size() != static_cast<size_t>(free.width) * static_cast<size_t>(free.height)) {
    return absl::InvalidArgumentError("thinning: malformed raster");
  }
  ThinningSnapshot out;
  out.image = free;
  for (uint8_t& v : out.image.free) v = v != 0;
  if (iterations == 0) return out;

  // Polls past the budget stop the thinning; the caller's own stop is honoured too.
  const int64_t budget = iterations < 0 ? -1 : 2 * static_cast<int64_t>(iterations);
  auto polls = std::make_shared<int64_t>(0);
  auto budget_spent = std::make_shared<bool>(false);
  StopCondition counting(stop.deadline(), [polls, budget, budget_spent, &stop] {
    if (stop.Check() == StopReason::kCancelled) return true;
    if (budget >= 0 && ++*polls > budget) {
      *budget_spent = true;
      return true;
    }
    return false;
  });
  ThinningOptions options;
  options.diagonal_pinch_blocked = free.diagonal_pinch_blocked;
  ThinningStats stats;
  const bool done =
      ThinZhangSuen(&out.image.free, free.width, free.height, options, &stats, counting);
  for (uint8_t& v : out.image.free) v = v != 0;
  if (done) {
    out.finished = true;
    out.iterations = stats.iterations;
    return out;
  }
  if (!*budget_spent) {
    return stop.Check() == StopReason::kCancelled
               ? absl::CancelledError("thinning cancelled")
               : absl::DeadlineExceededError("thinning: deadline exceeded");
  }
  out.iterations = iterations;
  return out;
}

}  // namespace dpnav
