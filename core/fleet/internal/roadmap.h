// The roadmap one robot radius plans on: the corner visibility graph of the
// map grown by that radius (its exact any-angle shortest paths), extra
// points (every robot's start and goal) joined to every corner and extra
// point they see, and a lattice of free points (cell centres on grids) with
// their 8 neighbours, joined to the corners and extra points near them: the
// places where a robot can wait or step aside out of another's way (a
// corner graph alone has no node inside a bay).
//
// Immutable after Build(); thread-compatible.
#ifndef DPNAV_CORE_FLEET_INTERNAL_ROADMAP_H_
#define DPNAV_CORE_FLEET_INTERNAL_ROADMAP_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/stop_condition.h"
#include "core/planning/visibility_graph.h"

namespace dpnav::fleet_internal {

class Roadmap {
 public:
  // `map` as given; it is inflated by `radius` here. Lattice points are
  // bounds.min + ((i + 1/2) h, (j + 1/2) h) for spacing h = `lattice` (0: none).
  static absl::StatusOr<std::unique_ptr<Roadmap>> Build(const Map& map, double radius,
                                                        const std::vector<Vec2>& extra,
                                                        double lattice, const StopCondition& stop);

  const CollisionChecker& checker() const { return *checker_; }
  size_t num_nodes() const { return nodes_.size(); }
  const Vec2& node(int v) const { return nodes_[v]; }
  // The node of extra point k (extra points equal to a corner share it), or
  // -1 when that point is not free.
  int extra_node(size_t k) const { return extra_node_[k]; }

  struct Edge {
    int to;
    double length;
  };
  const std::vector<Edge>& edges(int v) const { return adjacency_[v]; }

  // Shortest roadmap distances from `source` to every node (kForever when
  // unreachable); NO value on stop.
  absl::StatusOr<std::vector<double>> DistancesFrom(int source, const StopCondition& stop) const;

 private:
  static constexpr int64_t kMaxLatticePoints = int64_t{1} << 20;
  absl::Status AddLattice(double h, const StopCondition& stop);

  Map inflated_;
  std::unique_ptr<CollisionChecker> checker_;
  std::vector<Vec2> nodes_;
  std::vector<int> extra_node_;
  std::vector<std::vector<Edge>> adjacency_;
};

}  // namespace dpnav::fleet_internal

#endif  // DPNAV_CORE_FLEET_INTERNAL_ROADMAP_H_
