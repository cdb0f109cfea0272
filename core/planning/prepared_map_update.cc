// PreparedMap::CreateVersion: a live map's version prepared from its parent.
#include "absl/time/clock.h"
#include "core/planning/internal/visibility_update.h"
#include "core/planning/prepared_map.h"
#include "core/planning/status_macros.h"

namespace dpnav {
namespace {

// The boxes an edit can have changed in the map as planned on: the edit's
// boxes (for grids, the cells they stand for) grown by the robot radius,
// as InflateMap grows obstacles.
planning_internal::MapChange ChangeOf(const Map& edited, const MapEdit& edit, double radius) {
  const auto* grid = std::get_if<OccupancyGrid>(&edited);
  auto add = [&](const std::vector<Box>& from, std::vector<Box>* to) {
    for (const Box& b : from) {
      if (grid == nullptr) {
        to->push_back(b.Grown(radius));
        continue;
      }
      const CellRange c = CellsOverlapping(*grid, b);
      if (c.empty()) continue;
      const Box cells{grid->CellBox(c.i0, c.j0).min, grid->CellBox(c.i1 - 1, c.j1 - 1).max};
      to->push_back(cells.Grown(radius));
    }
  };
  planning_internal::MapChange change;
  add(edit.block, &change.blocked);
  add(edit.clear, &change.cleared);
  return change;
}

}  // namespace

absl::StatusOr<std::shared_ptr<const PreparedMap>> PreparedMap::CreateVersion(
    const PreparedMap& parent, const Map& edited, const MapEdit& edit, const StopCondition& stop) {
  DPNAV_ASSIGN_OR_RETURN(std::shared_ptr<const PreparedMap> version,
                         Create(edited, parent.options_, stop));
  const VisibilityGraph* parent_graph = parent.visibility_if_built();
  if (parent_graph == nullptr) return version;  // Built lazily, from scratch, if ever.
  const absl::Time t0 = absl::Now();
  auto graph = planning_internal::UpdateVisibilityGraph(
      *parent_graph, version->map_, *version->checker_,
      ChangeOf(edited, edit, parent.options_.robot_radius), stop);
  if (!graph.ok()) {
    const absl::StatusCode code = graph.status().code();
    if (code == absl::StatusCode::kDeadlineExceeded || code == absl::StatusCode::kCancelled) {
      return graph.status();
    }
    return version;  // Over the graph's limits: visibility() reports it as a build would.
  }
  absl::MutexLock lock(&version->visibility_mu_);
  version->visibility_ = std::make_unique<VisibilityGraph>(*std::move(graph));
  version->visibility_ms_ = absl::ToDoubleMilliseconds(absl::Now() - t0);
  version->visibility_ready_.store(true, std::memory_order_release);
  return version;
}

}  // namespace dpnav
