#include "core/planning/prepared_map.h"

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/planning/status_macros.h"
#include "spdlog/spdlog.h"

namespace dpnav {

absl::StatusOr<std::shared_ptr<const PreparedMap>> PreparedMap::Create(
    const Map& map, const PrepareOptions& options, const StopCondition& stop) {
  const absl::Time t0 = absl::Now();
  DPNAV_RETURN_IF_ERROR(ValidateMap(map));
  if (!std::isfinite(options.raster_resolution) || options.raster_resolution < 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "raster resolution must be finite and >= 0 (got ", options.raster_resolution, ")"));
  }
  auto prepared = std::shared_ptr<PreparedMap>(new PreparedMap());
  PrepareStats& s = prepared->stats_;
  prepared->options_ = options;
  DPNAV_ASSIGN_OR_RETURN(prepared->map_, InflateMap(map, options.robot_radius));
  prepared->checker_ = MakeCollisionChecker(prepared->map_);
  const absl::Time t_raster = absl::Now();
  s.inflate_ms = absl::ToDoubleMilliseconds(t_raster - t0);
  double raster_resolution = options.raster_resolution;
  if (const auto* g = std::get_if<OccupancyGrid>(&map)) {
    prepared->grid_resolution_ = g->resolution;
    // Grids are rasterised on their own cells, or finer when inflated.
    raster_resolution =
        options.robot_radius > 0 ? InflatedGridRasterResolution(*g, options.robot_radius) : 0;
  }
  DPNAV_ASSIGN_OR_RETURN(Raster raster, RasterizeMap(prepared->map_, raster_resolution));
  if (stop.ShouldStop()) return absl::DeadlineExceededError("map preparation stopped");
  const absl::Time t_skeleton = absl::Now();
  s.raster_ms = absl::ToDoubleMilliseconds(t_skeleton - t_raster);
  DPNAV_ASSIGN_OR_RETURN(prepared->skeleton_,
                         SkeletonGraph::Build(raster, *prepared->checker_, options.skeleton, stop));
  s.skeleton_ms = absl::ToDoubleMilliseconds(absl::Now() - t_skeleton);
  s.raster_width = raster.width;
  s.raster_height = raster.height;
  s.skeleton_vertices = prepared->skeleton_.num_vertices();
  s.skeleton_arcs = prepared->skeleton_.num_arcs();
  s.prepare_ms = absl::ToDoubleMilliseconds(absl::Now() - t0);
  size_t map_bytes = 0;
  if (const auto* w = std::get_if<RectWorld>(&prepared->map_)) {
    map_bytes = w->obstacles.capacity() * sizeof(Box);
  } else {
    map_bytes = std::get<OccupancyGrid>(prepared->map_).blocked.capacity();
  }
  s.bytes_held = sizeof(PreparedMap) + map_bytes + prepared->checker_->BytesHeld() +
                 prepared->skeleton_.BytesHeld();
  return std::shared_ptr<const PreparedMap>(std::move(prepared));
}

PrepareStats PreparedMap::stats() const {
  PrepareStats s = stats_;
  if (visibility_built()) {
    s.corner_graph_ms = visibility_ms_;
    s.corner_graph_bytes = visibility_->BytesHeld();
    s.prepare_ms += s.corner_graph_ms;
    s.bytes_held += s.corner_graph_bytes;
  }
  return s;
}

absl::StatusOr<const VisibilityGraph*> PreparedMap::visibility(const StopCondition& stop) const {
  if (visibility_ready_.load(std::memory_order_acquire)) return visibility_.get();
  visibility_mu_.Lock();
  while (visibility_building_) {
    // Another caller is building: wait for it in short slices, so that this
    // caller's own cancel callback (not a Mutex condition) is polled too.
    const auto done = [this]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(visibility_mu_) {
      return !visibility_building_;
    };
    if (visibility_mu_.AwaitWithTimeout(absl::Condition(&done), absl::Milliseconds(5))) break;
    if (StopReason why = stop.Check(); why != StopReason::kNone) {
      visibility_mu_.Unlock();
      return why == StopReason::kCancelled
                 ? absl::CancelledError("cancelled while waiting for the visibility graph")
                 : absl::DeadlineExceededError(
                       "deadline exceeded while waiting for the visibility graph");
    }
  }
  if (visibility_ != nullptr || !visibility_failure_.ok()) {
    absl::Status failure = visibility_failure_;
    visibility_mu_.Unlock();
    if (!failure.ok()) return failure;
    return visibility_.get();
  }
  visibility_building_ = true;
  visibility_mu_.Unlock();
  // Built outside the lock: waiters poll their own stop meanwhile.
  const absl::Time t0 = absl::Now();
  auto graph = VisibilityGraph::Build(map_, *checker_, stop);
  absl::MutexLock lock(&visibility_mu_);
  visibility_building_ = false;
  if (graph.ok()) {
    visibility_ = std::make_unique<VisibilityGraph>(std::move(graph).value());
    visibility_ms_ = absl::ToDoubleMilliseconds(absl::Now() - t0);
    visibility_ready_.store(true, std::memory_order_release);
    return visibility_.get();
  }
  const absl::StatusCode code = graph.status().code();
  // A stopped build says nothing about the map: the next caller tries again.
  if (code != absl::StatusCode::kDeadlineExceeded && code != absl::StatusCode::kCancelled) {
    visibility_failure_ = graph.status();
    spdlog::warn("visibility graph of '{}' cannot be built: {}", MapName(map_),
                 graph.status().ToString());
  }
  return graph.status();
}

const VisibilityGraph* PreparedMap::visibility_if_built() const {
  return visibility_ready_.load(std::memory_order_acquire) ? visibility_.get() : nullptr;
}

double InflatedGridRasterResolution(const OccupancyGrid& grid, double robot_radius) {
  const double r = robot_radius / grid.resolution;  // In cells.
  // The narrowest corridor left open: w cells with 2r < w.
  const double w = std::floor(2 * r) + 1;
  const double cells = static_cast<double>(grid.width) * grid.height;
  int k = 2;
  // Raster columns are aligned with the cell lines, 1/k wide: the first free
  // one beside a wall starts at ceil(r k) / k, and it must end by w - r.
  while (k < 16 && std::ceil(r * k) + 1 > k * (w - r) &&
         cells * (k + 1) * (k + 1) <= static_cast<double>(kMaxInflatedGridRasterCells)) {
    ++k;
  }
  while (k > 1 && cells * k * k > static_cast<double>(kMaxInflatedGridRasterCells)) --k;
  return grid.resolution / k;
}

namespace {

// The visibility graph's node count, or a bound on it: rectangle worlds at
// most four corners per box; grids the vertices with exactly one blocked
// cell among their four (the map's outside counts as blocked).
size_t ConvexCorners(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) return 4 * w->obstacles.size();
  const OccupancyGrid& g = std::get<OccupancyGrid>(map);
  size_t count = 0;
  for (int j = 0; j <= g.height; ++j) {
    for (int i = 0; i <= g.width; ++i) {
      const int blocked =
          g.Blocked(i - 1, j - 1) + g.Blocked(i, j - 1) + g.Blocked(i - 1, j) + g.Blocked(i, j);
      count += blocked == 1;
    }
  }
  return count;
}

}  // namespace

absl::StatusOr<const VisibilityGraph*> PreparedMap::refinement_visibility(
    const StopCondition& stop) const {
  if (const VisibilityGraph* built = visibility_if_built()) return built;
  absl::call_once(corners_once_, [this] { convex_corners_ = ConvexCorners(map_); });
  const size_t limit =
      std::holds_alternative<OccupancyGrid>(map_) ? VisibilityGraph::kMaxNodes : kRefinementCorners;
  if (convex_corners_ > limit) return nullptr;
  auto graph = visibility(stop);
  if (graph.ok()) return graph;
  const absl::StatusCode code = graph.status().code();
  if (code == absl::StatusCode::kDeadlineExceeded || code == absl::StatusCode::kCancelled) {
    return graph.status();
  }
  return nullptr;  // Over the graph's limits: dp_plus searches per query.
}

bool PreparedMap::visibility_built() const {
  return visibility_ready_.load(std::memory_order_acquire);
}

}  // namespace dpnav
