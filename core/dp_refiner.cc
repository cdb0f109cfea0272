// PLACEHOLDER (owner: dp helper).
#include "core/dp_refiner.h"
namespace dpnav {
PlanOutcome RefineDp(const Polyline& initial, const CollisionChecker&, const DpOptions&,
                     const StopCondition&, Polyline* out, PlanCounters*) {
  *out = initial;
  return PlanOutcome::kOk;
}
PlanOutcome RefineDpPlus(const Polyline& initial, const CollisionChecker&, const DpOptions&,
                         const StopCondition&, Polyline* out, PlanCounters*) {
  *out = initial;
  return PlanOutcome::kOk;
}
}  // namespace dpnav
