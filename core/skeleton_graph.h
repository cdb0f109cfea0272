// The skeleton graph (paper III.1, Fig. 2b): vertices at junctions and
// endpoints of the thinned free space, arcs along the pixel chains between
// them, each simplified to a polyline that is free in the exact map.
//
// Immutable after Build(); queries are const and thread-safe (per-query
// scratch is thread_local).
#ifndef DPNAV_CORE_SKELETON_GRAPH_H_
#define DPNAV_CORE_SKELETON_GRAPH_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/collision.h"
#include "core/geometry.h"
#include "core/plan_types.h"
#include "core/raster.h"
#include "core/stop_condition.h"

namespace dpnav {

struct SkeletonOptions {
  // Spurs (arcs to an endpoint) shorter than this, in world units, are pruned.
  // Negative = default (3 raster cells).
  double min_spur_length = -1;
};

class SkeletonGraph {
 public:
  struct Arc {
    uint32_t from = 0;
    uint32_t to = 0;
    Polyline polyline;  // from's position ... to's position, free in the map.
    double length = 0;
  };

  // `free_raster` is the conservative raster of free space; it is thinned
  // here. `checker` is the exact map, used to keep simplified arcs free.
  static absl::StatusOr<SkeletonGraph> Build(const Raster& free_raster,
                                             const CollisionChecker& checker,
                                             const SkeletonOptions& options,
                                             const StopCondition& stop = {});

  size_t num_vertices() const { return vertices_.size(); }
  size_t num_arcs() const { return arcs_.size(); }
  const std::vector<Vec2>& vertices() const { return vertices_; }
  const std::vector<Arc>& arcs() const { return arcs_; }
  size_t BytesHeld() const;

  // The skeleton (S-graph) path from start to goal: each joins the skeleton by
  // a free segment to a nearby skeleton point, then Dijkstra (A*) over the
  // graph. Start and goal are assumed free. NO_PATH when they are not
  // connected; DEADLINE_EXCEEDED / CANCELLED when `stop` fires.
  // A direct line of sight is answered directly.
  PlanOutcome ShortestPath(const Vec2& start, const Vec2& goal, const CollisionChecker& checker,
                           const StopCondition& stop, Polyline* path,
                           PlanCounters* counters) const;

  // Private representation; public so internal/ helpers can build it.
  std::vector<Vec2> vertices_;
  std::vector<Arc> arcs_;
  std::vector<std::vector<uint32_t>> adjacency_;  // vertex -> arc ids.
  // Skeleton pixels for finding the attachment points of start and goal.
  Raster skeleton_;                     // 1 = skeleton pixel.
  std::vector<uint32_t> pixel_arc_;     // Per raster cell: arc id or UINT32_MAX.
  std::vector<uint32_t> pixel_arc_pos_; // Index of the pixel along its arc chain.
  std::vector<std::vector<Vec2>> arc_chains_;  // Full pixel-centre chains per arc.
};

}  // namespace dpnav

#endif  // DPNAV_CORE_SKELETON_GRAPH_H_
