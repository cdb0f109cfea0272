// A deadline and a cancel check that long-running planning loops poll.
// Thread-safe when the cancel callback is (the server binds it to an atomic
// flag set by the RPC's OnCancel()).
#ifndef DPNAV_CORE_PLANNING_STOP_CONDITION_H_
#define DPNAV_CORE_PLANNING_STOP_CONDITION_H_

#include <functional>
#include <utility>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace dpnav {

enum class StopReason { kNone, kDeadlineExceeded, kCancelled };

class StopCondition {
 public:
  StopCondition() = default;
  StopCondition(absl::Time deadline, std::function<bool()> cancelled)
      : deadline_(deadline), cancelled_(std::move(cancelled)) {}

  absl::Time deadline() const { return deadline_; }

  // Cheap enough to call every few hundred operations.
  StopReason Check() const {
    if (cancelled_ && cancelled_()) return StopReason::kCancelled;
    if (deadline_ != absl::InfiniteFuture() && absl::Now() >= deadline_) {
      return StopReason::kDeadlineExceeded;
    }
    return StopReason::kNone;
  }
  bool ShouldStop() const { return Check() != StopReason::kNone; }

 private:
  absl::Time deadline_ = absl::InfiniteFuture();
  std::function<bool()> cancelled_;
};

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_STOP_CONDITION_H_
