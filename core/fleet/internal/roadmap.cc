#include "core/fleet/internal/roadmap.h"

#include <cmath>
#include <queue>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "core/fleet/internal/motion.h"
#include "core/planning/status_macros.h"

namespace dpnav::fleet_internal {
namespace {

absl::Status StopStatus(const StopCondition& stop) {
  switch (stop.Check()) {
    case StopReason::kNone:
      return absl::OkStatus();
    case StopReason::kDeadlineExceeded:
      return absl::DeadlineExceededError("deadline exceeded while building the roadmap");
    case StopReason::kCancelled:
      return absl::CancelledError("cancelled while building the roadmap");
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::unique_ptr<Roadmap>> Roadmap::Build(const Map& map, double radius,
                                                        const std::vector<Vec2>& extra,
                                                        double lattice, const StopCondition& stop) {
  auto inflated = InflateMap(map, radius);
  if (!inflated.ok()) return inflated.status();
  auto rm = std::unique_ptr<Roadmap>(new Roadmap());
  rm->inflated_ = *std::move(inflated);
  rm->checker_ = MakeCollisionChecker(rm->inflated_);
  auto graph = VisibilityGraph::Build(rm->inflated_, *rm->checker_, stop);
  if (!graph.ok()) return graph.status();
  const size_t corners = graph->num_nodes();
  rm->nodes_ = graph->nodes();
  rm->adjacency_.resize(corners);
  for (size_t v = 0; v < corners && !graph->edge_start().empty(); ++v) {
    for (uint32_t e = graph->edge_start()[v]; e < graph->edge_start()[v + 1]; ++e) {
      rm->adjacency_[v].push_back({static_cast<int>(graph->edge_to()[e]), graph->edge_len()[e]});
    }
  }
  // Extra points: equal points share one node, so that a goal on another
  // robot's start is one place in time.
  absl::flat_hash_map<std::pair<double, double>, int> by_point;
  for (size_t v = 0; v < corners; ++v) by_point[{rm->nodes_[v].x(), rm->nodes_[v].y()}] = v;
  rm->extra_node_.assign(extra.size(), -1);
  std::vector<int> added;
  for (size_t k = 0; k < extra.size(); ++k) {
    const Vec2& p = extra[k];
    if (!rm->checker_->PointFree(p)) continue;
    auto [it, inserted] = by_point.try_emplace({p.x(), p.y()}, static_cast<int>(rm->nodes_.size()));
    if (inserted) {
      rm->nodes_.push_back(p);
      rm->adjacency_.emplace_back();
      added.push_back(it->second);
    }
    rm->extra_node_[k] = it->second;
  }
  // Each added point joins every corner it sees and every added point before it.
  for (size_t i = 0; i < added.size(); ++i) {
    DPNAV_RETURN_IF_ERROR(StopStatus(stop));
    const int a = added[i];
    const Vec2 pa = rm->nodes_[a];
    auto join = [&](int b) {
      const Vec2& pb = rm->nodes_[b];
      if (!rm->checker_->SegmentFree(pa, pb)) return;
      const double len = (pb - pa).norm();
      rm->adjacency_[a].push_back({b, len});
      rm->adjacency_[b].push_back({a, len});
    };
    for (size_t c = 0; c < corners; ++c) join(static_cast<int>(c));
    for (size_t j = 0; j < i; ++j) join(added[j]);
  }
  if (lattice > 0) DPNAV_RETURN_IF_ERROR(rm->AddLattice(lattice, stop));
  return rm;
}

absl::Status Roadmap::AddLattice(double h, const StopCondition& stop) {
  const Box b = checker_->bounds();
  const int nx = static_cast<int>(std::floor(b.Width() / h));
  const int ny = static_cast<int>(std::floor(b.Height() / h));
  if (nx <= 0 || ny <= 0 || static_cast<int64_t>(nx) * ny > kMaxLatticePoints) {
    return absl::OkStatus();  // No lattice: the corner graph alone.
  }
  const size_t others = nodes_.size();  // Corners and extra points.
  std::vector<int> at(static_cast<size_t>(nx) * ny, -1);
  absl::flat_hash_map<std::pair<double, double>, int> existing;
  for (size_t v = 0; v < others; ++v) existing[{nodes_[v].x(), nodes_[v].y()}] = v;
  auto point = [&](int i, int j) {
    return Vec2(b.min.x() + (i + 0.5) * h, b.min.y() + (j + 0.5) * h);
  };
  for (int j = 0; j < ny; ++j) {
    DPNAV_RETURN_IF_ERROR(StopStatus(stop));
    for (int i = 0; i < nx; ++i) {
      const Vec2 p = point(i, j);
      if (!checker_->PointFree(p)) continue;
      if (auto it = existing.find({p.x(), p.y()}); it != existing.end()) {
        at[static_cast<size_t>(j) * nx + i] = it->second;  // A start or goal on the lattice.
        continue;
      }
      at[static_cast<size_t>(j) * nx + i] = static_cast<int>(nodes_.size());
      nodes_.push_back(p);
      adjacency_.emplace_back();
    }
  }
  auto join = [&](int a, int c) {
    if (a == c || !checker_->SegmentFree(nodes_[a], nodes_[c])) return;
    const double len = (nodes_[c] - nodes_[a]).norm();
    if (len == 0) return;
    adjacency_[a].push_back({c, len});
    adjacency_[c].push_back({a, len});
  };
  // Each lattice point joins its right, upper and two upper diagonal
  // neighbours (the other four join it).
  const int di[4] = {1, -1, 0, 1}, dj[4] = {0, 1, 1, 1};
  for (int j = 0; j < ny; ++j) {
    DPNAV_RETURN_IF_ERROR(StopStatus(stop));
    for (int i = 0; i < nx; ++i) {
      const int a = at[static_cast<size_t>(j) * nx + i];
      if (a < 0) continue;
      for (int k = 0; k < 4; ++k) {
        const int x = i + di[k], y = j + dj[k];
        if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
        const int c = at[static_cast<size_t>(y) * nx + x];
        if (c >= 0) join(a, c);
      }
    }
  }
  // Corners and extra points join the lattice points of the 3 x 3 cells
  // around them.
  for (size_t v = 0; v < others; ++v) {
    if (v % 1024 == 0) DPNAV_RETURN_IF_ERROR(StopStatus(stop));
    const Vec2 p = nodes_[v];
    const int ci = static_cast<int>(std::floor((p.x() - b.min.x()) / h));
    const int cj = static_cast<int>(std::floor((p.y() - b.min.y()) / h));
    for (int y = cj - 1; y <= cj + 1; ++y) {
      for (int x = ci - 1; x <= ci + 1; ++x) {
        if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
        const int c = at[static_cast<size_t>(y) * nx + x];
        if (c >= 0 && static_cast<size_t>(c) != v) join(static_cast<int>(v), c);
      }
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<double>> Roadmap::DistancesFrom(int source,
                                                           const StopCondition& stop) const {
  std::vector<double> dist(nodes_.size(), kForever);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[source] = 0;
  open.push({0, source});
  int polls = 0;
  while (!open.empty()) {
    auto [d, v] = open.top();
    open.pop();
    if (d > dist[v]) continue;
    if (++polls % 1024 == 0) DPNAV_RETURN_IF_ERROR(StopStatus(stop));
    for (const Edge& e : adjacency_[v]) {
      const double nd = d + e.length;
      if (nd < dist[e.to]) {
        dist[e.to] = nd;
        open.push({nd, e.to});
      }
    }
  }
  return dist;
}

}  // namespace dpnav::fleet_internal
