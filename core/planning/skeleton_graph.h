// The skeleton graph (paper III.1, Fig. 2b): vertices at junctions and
// endpoints of the thinned free space, arcs along the pixel chains between
// them, each simplified to a polyline that is free in the exact map.
//
// Build: Zhang-Suen thinning (core/thinning.h) of the conservative raster;
// junction pixels (> 2 skeleton neighbours) that touch are one vertex; a
// cycle without junctions gets one vertex; spurs shorter than
// min_spur_length are pruned (repeatedly, re-merging degree-2 vertices);
// each arc's chain is simplified by Douglas-Peucker that also splits
// wherever the simplified segment is not free by the exact collision test.
// A coarse block index over the skeleton pixels finds attachment points for
// queries without scanning the raster.
//
// Immutable after Build(); queries are const and thread-safe (per-query
// scratch is thread_local).
#ifndef DPNAV_CORE_PLANNING_SKELETON_GRAPH_H_
#define DPNAV_CORE_PLANNING_SKELETON_GRAPH_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/collision.h"
#include "core/planning/geometry.h"
#include "core/planning/plan_types.h"
#include "core/planning/raster.h"
#include "core/planning/stop_condition.h"

namespace dpnav {

struct SkeletonOptions {
  // Spurs (arcs to an endpoint) shorter than this, in world units, are pruned.
  // Negative = default (3 raster cells).
  double min_spur_length = -1;
  // Douglas-Peucker tolerance of the arc polylines, in world units.
  // Negative = default (1 raster cell).
  double simplify_tolerance = -1;
  // How many skeleton arcs (nearest visible pixel on each) a query's start and
  // goal are joined to.
  int attach_candidates = 8;
};

// What Build did (for the benchmark and the CLI's stderr line).
struct SkeletonBuildStats {
  int raster_width = 0;
  int raster_height = 0;
  int thinning_iterations = 0;
  uint64_t skeleton_pixels = 0;  // After thinning, before spur pruning.
  uint64_t spurs_pruned = 0;
  uint64_t polyline_points = 0;
  uint64_t collision_checks = 0;
  double thinning_ms = 0;
  double graph_ms = 0;  // Tracing, pruning, simplification, index.
};

class SkeletonGraph {
 public:
  struct Arc {
    uint32_t from = 0;
    uint32_t to = 0;
    Polyline polyline;  // from's position ... to's position, free in the map.
    double length = 0;  // Of the polyline.
  };

  // `free_raster` is the conservative raster of free space; it is thinned
  // here (on a copy). `checker` is the exact map, used to keep simplified
  // arcs free. INVALID_ARGUMENT for an inconsistent raster;
  // DEADLINE_EXCEEDED / CANCELLED when `stop` fires (polled between passes).
  static absl::StatusOr<SkeletonGraph> Build(const Raster& free_raster,
                                             const CollisionChecker& checker,
                                             const SkeletonOptions& options,
                                             const StopCondition& stop = {});

  size_t num_vertices() const { return vertices_.size(); }
  size_t num_arcs() const { return arcs_.size(); }
  const std::vector<Vec2>& vertices() const { return vertices_; }
  const std::vector<Arc>& arcs() const { return arcs_; }
  const SkeletonBuildStats& build_stats() const { return stats_; }
  // Skeleton pixels kept after pruning (each indexed once).
  size_t num_skeleton_pixels() const { return entries_.size(); }
  size_t BytesHeld() const;

  // The skeleton (S-graph) path from start to goal: each joins the skeleton by
  // free segments to nearby skeleton pixels (the nearest visible pixel on up
  // to attach_candidates arcs; the arc is split there; when none is visible,
  // or the search fails, a walk over free raster cells to the nearest
  // skeleton pixel), then A* with the Euclidean heuristic (the same answer
  // as Dijkstra) over the graph. Every segment of the returned path is free
  // by `checker`. Start and goal are assumed free. NO_PATH when they are not
  // connected (or no free attachment exists); DEADLINE_EXCEEDED / CANCELLED
  // when `stop` fires. A direct line of sight is answered directly as
  // [start, goal] (also when they coincide). Adds to
  // counters->expanded_nodes and counters->collision_checks.
  PlanOutcome ShortestPath(const Vec2& start, const Vec2& goal, const CollisionChecker& checker,
                           const StopCondition& stop, Polyline* path, PlanCounters* counters) const;

 private:
  struct IndexEntry {
    uint32_t ref;   // Arc id, or kLoneVertex | vertex id.
    uint32_t pos;   // Index along the arc's chain.
    uint32_t i, j;  // Raster cell.
  };
  struct Attachment;
  struct VirtualEdge;
  struct QueryScratch;
  static constexpr uint32_t kLoneVertex = 0x80000000u;

  Vec2 CellCenter(uint32_t cell) const {
    const uint32_t i = cell % static_cast<uint32_t>(raster_width_);
    const uint32_t j = cell / static_cast<uint32_t>(raster_width_);
    return origin_ + Vec2((i + 0.5) * resolution_, (j + 0.5) * resolution_);
  }
  Vec2 EntryPoint(const IndexEntry& e) const {
    return origin_ + Vec2((e.i + 0.5) * resolution_, (e.j + 0.5) * resolution_);
  }
  Vec2 ChainPoint(uint32_t arc, uint32_t pos) const {
    return CellCenter(chain_cells_[chain_start_[arc] + pos]);
  }
  uint32_t ChainSize(uint32_t arc) const { return chain_start_[arc + 1] - chain_start_[arc]; }
  // Estimated length along `arc` from chain position k1 to k2 (polyline
  // between them, straight to the ends).
  double PieceLength(uint32_t arc, uint32_t k1, uint32_t k2) const;
  // Appends the points after chain position k1 up to k2 along `arc`; every
  // appended segment is free (re-simplified from the chain where needed).
  void AppendPiece(uint32_t arc, uint32_t k1, uint32_t k2, const CollisionChecker& checker,
                   Polyline* out, uint64_t* checks) const;
  void CellOf(const Vec2& p, int* i, int* j) const;
  static bool Bit(const std::vector<uint64_t>& bits, size_t k) {
    return (bits[k >> 6] >> (k & 63)) & 1;
  }
  // Up to attach_candidates attachments of p (nearest visible skeleton pixel
  // of distinct arcs, nearest first). Gives up (setting *capped) after
  // max_misses blocked candidates before the first visible one (< 0: never).
  // Returns false when `stop` fired.
  bool FindAttachments(const Vec2& p, const CollisionChecker& checker, const StopCondition& stop,
                       int max_misses, std::vector<Attachment>* out, uint64_t* checks,
                       bool* capped) const;
  // Fallback when no skeleton pixel is visible from p (a pocket whose spur
  // was pruned, or a point seeing only other raster components): a
  // breadth-first walk over free raster cells from the cells p sees to the
  // nearest skeleton pixel; the walk, simplified, becomes the attachment's
  // via points. Appends at most one attachment; false when `stop` fired.
  bool WalkToSkeleton(const Vec2& p, const CollisionChecker& checker, const StopCondition& stop,
                      std::vector<Attachment>* out, std::vector<Vec2>* via, uint64_t* checks) const;
  // Virtual edges for the current attachments, then A*. kOk when the goal
  // was reached (the route is in the scratch).
  PlanOutcome Search(const Vec2& start, const Vec2& goal, const StopCondition& stop,
                     QueryScratch* sc, uint64_t* expanded) const;

  std::vector<Vec2> vertices_;
  std::vector<Arc> arcs_;
  // Vertex -> incident arcs (CSR; a loop is listed once).
  struct AdjEntry {
    double length;
    uint32_t other;  // The arc's other end.
    uint32_t arc;
  };
  std::vector<uint32_t> adj_start_;
  std::vector<AdjEntry> adj_;
  // Per arc: the full pixel chain (raster cell ids, CSR) and, per polyline
  // point, its chain position and the polyline length up to it (CSR).
  std::vector<uint32_t> chain_start_;
  std::vector<uint32_t> chain_cells_;
  std::vector<uint32_t> poly_start_;
  std::vector<uint32_t> poly_pos_;
  std::vector<double> poly_cum_;
  // Skeleton pixels bucketed by blocks of kBlock x kBlock cells (CSR).
  int blocks_x_ = 0, blocks_y_ = 0;
  std::vector<uint32_t> block_start_;
  std::vector<IndexEntry> entries_;
  // The conservative raster and the kept skeleton pixels, one bit per cell,
  // for the fallback walk.
  std::vector<uint64_t> free_bits_;
  std::vector<uint64_t> skeleton_bits_;
  bool diagonal_pinch_blocked_ = false;
  // Raster geometry.
  int raster_width_ = 0, raster_height_ = 0;
  double resolution_ = 1;
  Vec2 origin_{0, 0};
  double simplify_tolerance_ = 1;
  int attach_candidates_ = 8;
  SkeletonBuildStats stats_;
};

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_SKELETON_GRAPH_H_
