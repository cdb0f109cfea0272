// PLACEHOLDER (owner: skeleton helper).
#include "core/skeleton_graph.h"
namespace dpnav {
absl::StatusOr<SkeletonGraph> SkeletonGraph::Build(const Raster&, const CollisionChecker&,
                                                   const SkeletonOptions&, const StopCondition&) {
  return absl::UnimplementedError("skeleton");
}
size_t SkeletonGraph::BytesHeld() const { return 0; }
PlanOutcome SkeletonGraph::ShortestPath(const Vec2&, const Vec2&, const CollisionChecker&,
                                        const StopCondition&, Polyline*, PlanCounters*) const {
  return PlanOutcome::kNoPath;
}
}  // namespace dpnav
