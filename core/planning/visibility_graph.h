// The exact visibility graph (the paper's V-graph baseline): nodes are the
// convex corners of the blocked set (the union of the closed obstacles, or
// blocked cells, and the map's outside; core/collision.h), arcs join mutually visible nodes that
// are tangent at both ends. Per query only the start's and goal's edges are added (tested lazily,
// when A* with the Euclidean heuristic reaches them). The result is the exact Euclidean shortest
// path under core/collision.h.
//
// Immutable after Build(); ShortestPath is const and thread-safe.
#ifndef DPNAV_CORE_PLANNING_VISIBILITY_GRAPH_H_
#define DPNAV_CORE_PLANNING_VISIBILITY_GRAPH_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/plan_types.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

class VisibilityGraph {
 public:
  // An empty graph: answers a direct line of sight, NO_PATH otherwise.
  VisibilityGraph() = default;

  // Nodes: rectangle corners with exactly one blocked quadrant around them;
  // grid vertices with exactly one of their four cells blocked. Edges: pairs
  // of mutually visible nodes that are tangent at both ends. RESOURCE_EXHAUSTED
  // beyond kMaxNodes / kMaxEdges; DEADLINE_EXCEEDED / CANCELLED from `stop`.
  static constexpr size_t kMaxNodes = 30000;
  static constexpr size_t kMaxEdges = size_t{1} << 24;  // Directed (~200 MB).
  static absl::StatusOr<VisibilityGraph> Build(const Map& map, const CollisionChecker& checker,
                                               const StopCondition& stop = {});

  // The exact shortest path (start, corners..., goal) between two free
  // points, or NO_PATH; DEADLINE_EXCEEDED / CANCELLED when `stop` fires
  // (polled every few hundred steps). Per-query scratch is thread_local.
  PlanOutcome ShortestPath(const Vec2& start, const Vec2& goal, const CollisionChecker& checker,
                           const StopCondition& stop, Polyline* path, PlanCounters* counters) const;

  size_t num_nodes() const { return nodes_.size(); }
  size_t num_edges() const;  // Undirected.
  const std::vector<Vec2>& nodes() const { return nodes_; }
  // Read access to the graph for dp_plus's bounded search
  // (core/internal/dp_vis.cc): per node its tangent quadrants, and the CSR
  // adjacency (edges of node v: edge_to()[edge_start()[v] .. edge_start()[v+1])).
  const std::vector<uint8_t>& quadrants() const { return quadrants_; }
  const std::vector<uint32_t>& edge_start() const { return edge_start_; }
  const std::vector<uint32_t>& edge_to() const { return edge_to_; }
  const std::vector<double>& edge_len() const { return edge_len_; }
  size_t BytesHeld() const;

  // A graph from its parts (for the incremental update of a live map's
  // version, core/planning/internal/visibility_update.h): adjacency lists as
  // CSR, both directions of every edge, lengths recomputed here.
  static VisibilityGraph FromParts(std::vector<Vec2> nodes, std::vector<uint8_t> quadrants,
                                   std::vector<uint32_t> edge_start, std::vector<uint32_t> edge_to);

 private:
  std::vector<Vec2> nodes_;
  // Per node, its tangent quadrants (see core/internal/visibility_tangent.h).
  std::vector<uint8_t> quadrants_;
  std::vector<uint32_t> edge_start_;  // CSR offsets, nodes_.size() + 1 (or empty).
  std::vector<uint32_t> edge_to_;     // Both directions of every edge.
  std::vector<double> edge_len_;      // Double: ties must not hide the optimum.
};

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_VISIBILITY_GRAPH_H_
