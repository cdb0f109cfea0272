// A map made ready for planning: the inflated map, its collision index, the
// skeleton graph and, built on first use, the visibility graph.
//
// Immutable after Create() except for the lazy visibility graph, which is
// built under a mutex by one caller at a time; share it across threads by
// std::shared_ptr<const>. Every accessor is thread-safe.
#ifndef DPNAV_CORE_PLANNING_PREPARED_MAP_H_
#define DPNAV_CORE_PLANNING_PREPARED_MAP_H_

#include <atomic>
#include <memory>

#include "absl/base/call_once.h"
#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/map_edit.h"
#include "core/planning/raster.h"
#include "core/planning/skeleton_graph.h"
#include "core/planning/stop_condition.h"
#include "core/planning/visibility_graph.h"

namespace dpnav {

struct PrepareOptions {
  double robot_radius = 0;  // World units; the map is inflated by it.
  // Rectangle worlds; 0 = DefaultRasterResolution. Grids use their own cells
  // at r = 0 and InflatedGridRasterResolution for r > 0.
  double raster_resolution = 0;
  SkeletonOptions skeleton;
};

struct PrepareStats {
  int raster_width = 0;
  int raster_height = 0;
  size_t skeleton_vertices = 0;
  size_t skeleton_arcs = 0;
  // Wall time of everything the preparation builds for the planners: the
  // sum of the parts below (and the checks between them). Includes the
  // corner (visibility) graph once it is built.
  double prepare_ms = 0;
  size_t bytes_held = 0;  // Likewise, the corner graph included once built.
  // The parts of prepare_ms: checking and inflating the map by the robot
  // radius (with its collision checker), rasterising, thinning and building
  // the skeleton graph, and the corner graph (0 until built).
  double inflate_ms = 0;
  double raster_ms = 0;
  double skeleton_ms = 0;
  double corner_graph_ms = 0;
  size_t corner_graph_bytes = 0;  // The corner graph's part of bytes_held.
};

// The skeleton raster's resolution for a grid of cell size `resolution`
// inflated by `robot_radius` > 0: the cell split into k parts, k the least
// (from 2) for which every corridor of the narrowest width w (in cells) that
// the radius leaves open (2r < w) keeps a free raster column, at most 16 and
// at most kMaxInflatedGridRasterCells raster cells in all. A corridor the
// raster still closes is found by the planner's visibility fallback.
inline constexpr int64_t kMaxInflatedGridRasterCells = int64_t{1} << 22;
double InflatedGridRasterResolution(const OccupancyGrid& grid, double robot_radius);

class PreparedMap {
 public:
  static absl::StatusOr<std::shared_ptr<const PreparedMap>> Create(const Map& map,
                                                                   const PrepareOptions& options,
                                                                   const StopCondition& stop = {});

  // A live map's new version: `edited` is the map `parent` was prepared from
  // with `edit` applied (ApplyMapEdit), prepared with parent's options. The
  // same result as Create(edited, parent.options()) followed by
  // visibility(), except that when the parent's corner graph is built the
  // version's is derived from it (core/planning/internal/visibility_update.h)
  // instead of built from scratch (prepared_map_update.cc).
  static absl::StatusOr<std::shared_ptr<const PreparedMap>> CreateVersion(
      const PreparedMap& parent, const Map& edited, const MapEdit& edit,
      const StopCondition& stop = {});

  // Inflated by the robot radius (a grid with r > 0 becomes a RectWorld).
  const Map& map() const { return map_; }
  // The cell size of the map as given when it is a grid (also when inflated
  // into a RectWorld), else 0.
  double grid_resolution() const { return grid_resolution_; }
  const PrepareOptions& options() const { return options_; }
  const CollisionChecker& checker() const { return *checker_; }
  const SkeletonGraph& skeleton() const { return skeleton_; }
  // The preparation's figures; the corner graph's part appears once it is
  // built (visibility(), refinement_visibility()).
  PrepareStats stats() const;
  // The visibility graph, built on the first call that needs it; later calls
  // return the same graph. The build is bound to the caller's `stop`: when it
  // fires (DEADLINE_EXCEEDED / CANCELLED) nothing is kept, and the next caller
  // builds again; a caller that finds another one building waits for it, or
  // for its own `stop`. A graph that cannot be built for this map (over
  // VisibilityGraph's node or edge limit: RESOURCE_EXHAUSTED) fails every
  // later call with the same status at once.
  //
  // Built lazily rather than in Create(): a map over the limit, or one whose
  // graph takes seconds, would make every preparation pay for a planner few
  // queries choose; the server builds the small maps' graph with the
  // preparation (refinement_visibility, server/map_registry.cc).
  absl::StatusOr<const VisibilityGraph*> visibility(const StopCondition& stop = {}) const;
  bool visibility_built() const;
  // The graph once built, else nullptr; never builds.
  const VisibilityGraph* visibility_if_built() const;
  // The visibility graph for dp_plus's corner search: the graph when it is
  // built already (by any caller), else visibility(stop) when its build is
  // cheap enough to make: grids (built by a sweep from each corner) up to
  // VisibilityGraph's own limits, rectangle worlds (tested pair by pair) up
  // to kRefinementCorners corners (counted once, before any build). nullptr
  // otherwise, and for a graph over its limits (dp_plus then searches the
  // corners per query, and its result does not claim to be exact). Fails
  // only when `stop` fires during the build.
  static constexpr size_t kRefinementCorners = 8000;
  absl::StatusOr<const VisibilityGraph*> refinement_visibility(
      const StopCondition& stop = {}) const;

 private:
  PreparedMap() = default;

  Map map_;
  double grid_resolution_ = 0;
  PrepareOptions options_;
  std::unique_ptr<CollisionChecker> checker_;
  SkeletonGraph skeleton_;
  PrepareStats stats_;
  mutable absl::Mutex visibility_mu_;
  mutable bool visibility_building_ ABSL_GUARDED_BY(visibility_mu_) = false;
  // Set once under visibility_mu_ (with visibility_ready_), then read-only.
  mutable std::unique_ptr<VisibilityGraph> visibility_;
  mutable absl::Status visibility_failure_ ABSL_GUARDED_BY(visibility_mu_);
  mutable std::atomic<bool> visibility_ready_{false};
  mutable double visibility_ms_ = 0;  // Written before visibility_ready_.
  mutable absl::once_flag corners_once_;
  mutable size_t convex_corners_ = 0;
};

}  // namespace dpnav

#endif  // DPNAV_CORE_PLANNING_PREPARED_MAP_H_
