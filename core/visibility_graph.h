// The exact visibility graph (the paper's V-graph baseline): nodes are the
// obstacles' convex corners (for grids, the convex corners of blocked
// regions), arcs join mutually visible nodes. Per query only the start's and
// goal's visibility is computed, then A* with the Euclidean heuristic.
// The result is the exact Euclidean shortest path under core/collision.h.
//
// Immutable after Build(); ShortestPath is const and thread-safe.
#ifndef DPNAV_CORE_VISIBILITY_GRAPH_H_
#define DPNAV_CORE_VISIBILITY_GRAPH_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/collision.h"
#include "core/map.h"
#include "core/plan_types.h"
#include "core/stop_condition.h"

namespace dpnav {

class VisibilityGraph {
 public:
  static absl::StatusOr<VisibilityGraph> Build(const Map& map, const CollisionChecker& checker,
                                               const StopCondition& stop = {});

  PlanOutcome ShortestPath(const Vec2& start, const Vec2& goal, const CollisionChecker& checker,
                           const StopCondition& stop, Polyline* path,
                           PlanCounters* counters) const;

  size_t num_nodes() const { return nodes_.size(); }
  size_t num_edges() const;
  const std::vector<Vec2>& nodes() const { return nodes_; }
  size_t BytesHeld() const;

 private:
  std::vector<Vec2> nodes_;
  std::vector<uint32_t> edge_start_;  // CSR offsets, nodes_.size() + 1.
  std::vector<uint32_t> edge_to_;
  std::vector<float> edge_len_;
};

}  // namespace dpnav

#endif  // DPNAV_CORE_VISIBILITY_GRAPH_H_
