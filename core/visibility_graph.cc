// PLACEHOLDER (owner: visibility helper).
#include "core/visibility_graph.h"
namespace dpnav {
absl::StatusOr<VisibilityGraph> VisibilityGraph::Build(const Map&, const CollisionChecker&,
                                                       const StopCondition&) {
  return absl::UnimplementedError("visibility");
}
size_t VisibilityGraph::num_edges() const { return 0; }
size_t VisibilityGraph::BytesHeld() const { return 0; }
PlanOutcome VisibilityGraph::ShortestPath(const Vec2&, const Vec2&, const CollisionChecker&,
                                          const StopCondition&, Polyline*, PlanCounters*) const {
  return PlanOutcome::kNoPath;
}
}  // namespace dpnav
