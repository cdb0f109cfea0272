#include "core/planning/internal/visibility_update.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/planning/internal/visibility_grid.h"
#include "core/planning/internal/visibility_tangent.h"

namespace dpnav::planning_internal {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

absl::Status StopStatus(StopReason why) {
  return why == StopReason::kCancelled
             ? absl::CancelledError("visibility graph update cancelled")
             : absl::DeadlineExceededError("visibility graph update ran out of time");
}

// The closed segment ab meets the closed box c (separating axes: x, y and the
// segment's normal).
bool SegmentMeetsBox(const Vec2& a, const Vec2& b, const Box& c) {
  if (std::max(a.x(), b.x()) < c.min.x() || std::min(a.x(), b.x()) > c.max.x() ||
      std::max(a.y(), b.y()) < c.min.y() || std::min(a.y(), b.y()) > c.max.y()) {
    return false;
  }
  bool pos = false, neg = false;
  for (const Vec2& k : {c.min, Vec2(c.max.x(), c.min.y()), c.max, Vec2(c.min.x(), c.max.y())}) {
    const double o = Cross(a, b, k);
    pos = pos || o >= 0;
    neg = neg || o <= 0;
  }
  return pos && neg;
}

bool MeetsAny(const Vec2& a, const Vec2& b, const std::vector<Box>& boxes) {
  for (const Box& c : boxes) {
    if (SegmentMeetsBox(a, b, c)) return true;
  }
  return false;
}

bool InAny(const Vec2& p, const std::vector<Box>& boxes) {
  for (const Box& c : boxes) {
    if (c.ContainsClosed(p)) return true;
  }
  return false;
}

// The map as the update sees it. Region tests run in "local" coordinates:
// world coordinates for rectangle worlds (change boxes grown by a hair, so
// rounding can only make a test say "meets"), lattice vertex indices for
// grids (exact integers; change boxes widened to whole cells and one more).
class Space {
 public:
  Space(const Map& map, const CollisionChecker& checker, const MapChange& change)
      : checker_(checker), grid_(std::get_if<OccupancyGrid>(&map)) {
    if (grid_ != nullptr) {
      padded_ = std::make_unique<PaddedGrid>(*grid_);
      for (const Box& b : change.blocked) blocked_.push_back(ToLattice(b));
      for (const Box& b : change.cleared) cleared_.push_back(ToLattice(b));
    } else {
      world_ = &std::get<RectWorld>(map);
      const Box bounds = MapBounds(map);
      const double eps = 1e-9 * (std::abs(bounds.min.x()) + std::abs(bounds.min.y()) +
                                 bounds.Width() + bounds.Height() + 1);
      for (const Box& b : change.blocked) blocked_.push_back(b.Grown(eps));
      for (const Box& b : change.cleared) cleared_.push_back(b.Grown(eps));
    }
    all_ = blocked_;
    all_.insert(all_.end(), cleared_.begin(), cleared_.end());
  }

  bool is_grid() const { return grid_ != nullptr; }
  const std::vector<Box>& blocked() const { return blocked_; }
  const std::vector<Box>& cleared() const { return cleared_; }
  const std::vector<Box>& all() const { return all_; }

  Vec2 Local(const Vec2& world) const {
    if (grid_ == nullptr) return world;
    return Vec2(std::round((world.x() - grid_->origin.x()) / grid_->resolution),
                std::round((world.y() - grid_->origin.y()) / grid_->resolution));
  }
  Vec2 World(int i, int j) const {
    return grid_->origin + Vec2(i * grid_->resolution, j * grid_->resolution);
  }
  // a and b are nodes, in local coordinates (a before b in node order).
  // `recent` (grids; may be null): blockers of earlier segments from a.
  bool SegmentFree(const Vec2& a_local, const Vec2& b_local, const Vec2& a, const Vec2& b,
                   RecentBlockingCells* recent = nullptr) const {
    if (grid_ == nullptr) return checker_.SegmentFree(a, b);
    const int xa = static_cast<int>(a_local.x()), ya = static_cast<int>(a_local.y());
    const int xb = static_cast<int>(b_local.x()), yb = static_cast<int>(b_local.y());
    if (recent == nullptr) return padded_->OpenSegmentFree(xa, ya, xb, yb, nullptr);
    if (recent->Block(xa, ya, xb, yb)) return false;
    std::pair<int, int> blocker{std::numeric_limits<int>::min(), 0};
    if (padded_->OpenSegmentFree(xa, ya, xb, yb, &blocker)) return true;
    if (blocker.first != std::numeric_limits<int>::min()) recent->Add(blocker);
    return false;
  }
  const OccupancyGrid& grid() const { return *grid_; }
  const PaddedGrid& padded() const { return *padded_; }
  const RectWorld& world() const { return *world_; }

 private:
  Box ToLattice(const Box& b) const {
    const double ox = grid_->origin.x(), oy = grid_->origin.y(), r = grid_->resolution;
    auto lo = [&](double v, double o, int n) {
      return std::clamp(std::floor((v - o) / r) - 1, 0.0, static_cast<double>(n));
    };
    auto hi = [&](double v, double o, int n) {
      return std::clamp(std::ceil((v - o) / r) + 1, 0.0, static_cast<double>(n));
    };
    return Box{Vec2(lo(b.min.x(), ox, grid_->width), lo(b.min.y(), oy, grid_->height)),
               Vec2(hi(b.max.x(), ox, grid_->width), hi(b.max.y(), oy, grid_->height))};
  }

  const CollisionChecker& checker_;
  const OccupancyGrid* grid_ = nullptr;
  const RectWorld* world_ = nullptr;
  std::unique_ptr<PaddedGrid> padded_;
  std::vector<Box> blocked_, cleared_, all_;
};

struct Node {
  Vec2 pos;
  Vec2 local;
  uint8_t quadrant = 0;
  uint32_t parent = kNone;  // Its index in the parent graph when kept.
};

// The edited grid's nodes inside the change: vertices with exactly one
// blocked cell around them (as in VisibilityGraph::Build).
void FreshGridNodes(const Space& space, std::vector<Node>* out) {
  const PaddedGrid& g = space.padded();
  std::vector<std::pair<int, int>> cand;  // (j, i): row-major order.
  for (const Box& b : space.all()) {
    for (int j = static_cast<int>(b.min.y()); j <= static_cast<int>(b.max.y()); ++j) {
      for (int i = static_cast<int>(b.min.x()); i <= static_cast<int>(b.max.x()); ++i) {
        cand.emplace_back(j, i);
      }
    }
  }
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  for (const auto& [j, i] : cand) {
    if (g.BlockedAround(i, j) != 1) continue;
    const uint8_t q = g.Blocked(i, j)           ? 1
                      : g.Blocked(i - 1, j)     ? 2
                      : g.Blocked(i - 1, j - 1) ? 4
                                                : 8;
    out->push_back({space.World(i, j), Vec2(i, j), q, kNone});
  }
}

// The edited world's nodes inside the change: corners of boxes near it with
// exactly one blocked quadrant (as in VisibilityGraph::Build).
void FreshRectNodes(const Space& space, std::vector<Node>* out) {
  const RectWorld& w = space.world();
  const Box bounds{w.origin, w.origin + Vec2(w.width, w.height)};
  std::vector<Box> near;
  for (const Box& b : w.obstacles) {
    if (!(b.Width() > 0 && b.Height() > 0)) continue;
    for (const Box& c : space.all()) {
      if (b.min.x() <= c.max.x() && c.min.x() <= b.max.x() && b.min.y() <= c.max.y() &&
          c.min.y() <= b.max.y()) {
        near.push_back(b);
        break;
      }
    }
  }
  std::vector<Vec2> corners;
  for (const Box& b : near) {
    for (const Vec2& c : {b.min, Vec2(b.max.x(), b.min.y()), b.max, Vec2(b.min.x(), b.max.y())}) {
      if (bounds.ContainsClosed(c) && InAny(c, space.all())) corners.push_back(c);
    }
  }
  auto less = [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  std::sort(corners.begin(), corners.end(), less);
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  const Box outside[4] = {
      Box{Vec2(-kInf, -kInf), Vec2(bounds.min.x(), kInf)},
      Box{Vec2(bounds.max.x(), -kInf), Vec2(kInf, kInf)},
      Box{Vec2(-kInf, -kInf), Vec2(kInf, bounds.min.y())},
      Box{Vec2(-kInf, bounds.max.y()), Vec2(kInf, kInf)},
  };
  for (const Vec2& c : corners) {
    LocalBlocking lb;
    for (const Box& o : outside) lb.AddBox(o, c);
    for (const Box& b : near) lb.AddBox(b, c);
    if (lb.interior || __builtin_popcount(lb.quadrants) != 1) continue;
    out->push_back({c, c, lb.quadrants, kNone});
  }
}

// The nodes of the edited map in Build's order: the parent's outside the
// change, and the fresh ones inside it.
absl::StatusOr<std::vector<Node>> UpdatedNodes(const VisibilityGraph& parent, const Space& space) {
  std::vector<Node> nodes;
  const std::vector<Vec2>& old = parent.nodes();
  for (uint32_t v = 0; v < old.size(); ++v) {
    const Vec2 local = space.Local(old[v]);
    if (!InAny(local, space.all())) nodes.push_back({old[v], local, parent.quadrants()[v], v});
  }
  if (space.is_grid()) {
    FreshGridNodes(space, &nodes);
  } else {
    FreshRectNodes(space, &nodes);
  }
  // Rectangle worlds: by (x, y); grids: row-major, by (y, x).
  const bool grid = space.is_grid();
  std::sort(nodes.begin(), nodes.end(), [grid](const Node& a, const Node& b) {
    const Vec2 &p = a.local, &q = b.local;
    if (grid) return p.y() < q.y() || (p.y() == q.y() && p.x() < q.x());
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  if (nodes.size() > VisibilityGraph::kMaxNodes) {
    return absl::ResourceExhaustedError(absl::StrCat("visibility graph: ", nodes.size(),
                                                     " corner nodes exceed the limit of ",
                                                     VisibilityGraph::kMaxNodes));
  }
  return nodes;
}

class PairCollector {
 public:
  PairCollector(const std::vector<Node>& nodes, const Space& space)
      : nodes_(nodes), space_(space) {}

  // Tangent at both ends and free: an edge (a < b).
  // `recent`: blockers of earlier segments from one of the two ends.
  absl::Status Test(uint32_t a, uint32_t b, RecentBlockingCells* recent = nullptr) {
    const Node &na = nodes_[a], &nb = nodes_[b];
    const Vec2 u = nb.pos - na.pos;
    if (!Taut(na.quadrant, u) || !Taut(nb.quadrant, -u)) return absl::OkStatus();
    if (!space_.SegmentFree(na.local, nb.local, na.pos, nb.pos, recent)) return absl::OkStatus();
    return Add(a, b);
  }
  absl::Status Add(uint32_t a, uint32_t b) {
    if (2 * (pairs_.size() + 1) > VisibilityGraph::kMaxEdges) {
      return absl::ResourceExhaustedError(absl::StrCat("visibility graph: more than ",
                                                       VisibilityGraph::kMaxEdges / 2, " edges (",
                                                       nodes_.size(), " nodes)"));
    }
    pairs_.emplace_back(a, b);
    return absl::OkStatus();
  }
  std::vector<std::pair<uint32_t, uint32_t>>& pairs() { return pairs_; }

 private:
  const std::vector<Node>& nodes_;
  const Space& space_;
  std::vector<std::pair<uint32_t, uint32_t>> pairs_;
};

// The parent's edges between kept nodes: kept when away from the change,
// tested again when they meet only blocked boxes; those meeting a cleared
// box are left to KeptPairsAcrossClears.
absl::Status ParentEdges(const VisibilityGraph& parent, const std::vector<Node>& nodes,
                         const Space& space, const StopCondition& stop, PairCollector* out) {
  std::vector<uint32_t> renamed(parent.num_nodes(), kNone);
  for (uint32_t v = 0; v < nodes.size(); ++v) {
    if (nodes[v].parent != kNone) renamed[nodes[v].parent] = v;
  }
  const auto& start = parent.edge_start();
  const auto& to = parent.edge_to();
  for (uint32_t v = 0; v < parent.num_nodes(); ++v) {
    if ((v & 255) == 0) {
      if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
    }
    const uint32_t a = renamed[v];
    if (a == kNone) continue;
    for (uint32_t e = start[v]; e < start[v + 1]; ++e) {
      const uint32_t w = to[e];
      if (w < v || renamed[w] == kNone) continue;
      const uint32_t b = renamed[w];
      const Vec2 &pa = nodes[a].local, &pb = nodes[b].local;
      if (MeetsAny(pa, pb, space.cleared())) continue;
      absl::Status s = MeetsAny(pa, pb, space.blocked()) ? out->Test(std::min(a, b), std::max(a, b))
                                                         : out->Add(std::min(a, b), std::max(a, b));
      if (!s.ok()) return s;
    }
  }
  return absl::OkStatus();
}

// Every pair with a fresh end.
absl::Status FreshPairs(const std::vector<Node>& nodes, const StopCondition& stop,
                        PairCollector* out) {
  const uint32_t n = static_cast<uint32_t>(nodes.size());
  for (uint32_t f = 0; f < n; ++f) {
    if (nodes[f].parent != kNone) continue;
    if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
    RecentBlockingCells recent;
    for (uint32_t u = 0; u < n; ++u) {
      if (u == f || (nodes[u].parent == kNone && u < f)) continue;
      if (absl::Status s = out->Test(std::min(f, u), std::max(f, u), &recent); !s.ok()) return s;
    }
  }
  return absl::OkStatus();
}

// The kept nodes on a uniform grid of buckets (local coordinates), each
// bucket's nodes in increasing order, its box grown by a hair so that
// rounding in the cone test below can only keep a bucket.
class KeptBuckets {
 public:
  explicit KeptBuckets(const std::vector<Node>& nodes) {
    Box b{Vec2(kInf, kInf), Vec2(-kInf, -kInf)};
    size_t kept = 0;
    for (const Node& v : nodes) {
      if (v.parent == kNone) continue;
      b.min = b.min.cwiseMin(v.local);
      b.max = b.max.cwiseMax(v.local);
      ++kept;
    }
    if (kept == 0) return;
    side_ = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(kept)) / 3), 1, 64);
    bounds_ = b;
    bw_ = std::max(b.Width(), 1e-300) / side_;
    bh_ = std::max(b.Height(), 1e-300) / side_;
    eps_ = 1e-9 * (std::abs(b.min.x()) + std::abs(b.min.y()) + b.Width() + b.Height() + 1);
    start_.assign(static_cast<size_t>(side_) * side_ + 1, 0);
    for (const Node& v : nodes) {
      if (v.parent != kNone) ++start_[Of(v.local) + 1];
    }
    for (size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
    items_.resize(start_.back());
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (uint32_t v = 0; v < nodes.size(); ++v) {
      if (nodes[v].parent != kNone) items_[fill[Of(nodes[v].local)]++] = v;
    }
  }

  // Calls f(b) for every kept node b > a in a bucket that may hold points p
  // with segment (from, p) meeting one of `boxes` (from outside them all).
  template <typename F>
  absl::Status ForNodesBehind(const Vec2& from, uint32_t a, const std::vector<Box>& boxes,
                              F&& f) const {
    for (int j = 0; j < side_; ++j) {
      for (int i = 0; i < side_; ++i) {
        const Box cell{bounds_.min + Vec2(i * bw_ - eps_, j * bh_ - eps_),
                       bounds_.min + Vec2((i + 1) * bw_ + eps_, (j + 1) * bh_ + eps_)};
        bool maybe = false;
        for (const Box& c : boxes) maybe = maybe || MayMeetCone(from, c, cell);
        if (!maybe) continue;
        const size_t k = static_cast<size_t>(j) * side_ + i;
        const uint32_t* first =
            std::upper_bound(items_.data() + start_[k], items_.data() + start_[k + 1], a);
        for (const uint32_t* it = first; it != items_.data() + start_[k + 1]; ++it) {
          if (absl::Status s = f(*it); !s.ok()) return s;
        }
      }
    }
    return absl::OkStatus();
  }

 private:
  size_t Of(const Vec2& p) const {
    const int i = std::clamp(static_cast<int>((p.x() - bounds_.min.x()) / bw_), 0, side_ - 1);
    const int j = std::clamp(static_cast<int>((p.y() - bounds_.min.y()) / bh_), 0, side_ - 1);
    return static_cast<size_t>(j) * side_ + i;
  }
  // The cone from `apex` (outside c) spanned by c is the meet of two half
  // planes through the apex and c's extreme corners: `cell` is outside it
  // when all its corners lie strictly outside one of them.
  static bool MayMeetCone(const Vec2& apex, const Box& c, const Box& cell) {
    const Vec2 cc[4] = {c.min, Vec2(c.max.x(), c.min.y()), c.max, Vec2(c.min.x(), c.max.y())};
    if (c.ContainsClosed(apex)) return true;
    int lft = 0, rgt = 0;  // Extreme corners: all others right of (left of) apex -> it.
    for (int k = 1; k < 4; ++k) {
      if (Cross(apex, cc[lft], cc[k]) > 0) lft = k;
      if (Cross(apex, cc[rgt], cc[k]) < 0) rgt = k;
    }
    const Vec2 pc[4] = {cell.min, Vec2(cell.max.x(), cell.min.y()), cell.max,
                        Vec2(cell.min.x(), cell.max.y())};
    bool all_left = true, all_right = true;
    for (const Vec2& p : pc) {
      all_left = all_left && Cross(apex, cc[lft], p) > 0;
      all_right = all_right && Cross(apex, cc[rgt], p) < 0;
    }
    return !all_left && !all_right;
  }

  Box bounds_;
  int side_ = 0;
  double bw_ = 1, bh_ = 1, eps_ = 0;
  std::vector<uint32_t> start_, items_;
};

// Pairs of kept nodes whose segment meets a cleared box: they may see each
// other now. Only nodes in buckets behind a cleared box (seen from the
// first node) are tried.
absl::Status KeptPairsAcrossClears(const std::vector<Node>& nodes, const Space& space,
                                   const StopCondition& stop, PairCollector* out) {
  if (space.cleared().empty()) return absl::OkStatus();
  const KeptBuckets buckets(nodes);
  const uint32_t n = static_cast<uint32_t>(nodes.size());
  for (uint32_t a = 0; a < n; ++a) {
    if (nodes[a].parent == kNone) continue;
    if (StopReason why = stop.Check(); why != StopReason::kNone) return StopStatus(why);
    const Node& na = nodes[a];
    RecentBlockingCells recent;
    absl::Status s = buckets.ForNodesBehind(na.local, a, space.cleared(), [&](uint32_t b) {
      const Node& nb = nodes[b];
      const Vec2 u = nb.pos - na.pos;
      if (!Taut(na.quadrant, u) || !Taut(nb.quadrant, -u)) return absl::OkStatus();
      if (!MeetsAny(na.local, nb.local, space.cleared())) return absl::OkStatus();
      if (!space.SegmentFree(na.local, nb.local, na.pos, nb.pos, &recent)) {
        return absl::OkStatus();
      }
      return out->Add(a, b);
    });
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<VisibilityGraph> UpdateVisibilityGraph(const VisibilityGraph& parent, const Map& map,
                                                      const CollisionChecker& checker,
                                                      const MapChange& change,
                                                      const StopCondition& stop) {
  const Space space(map, checker, change);
  auto updated = UpdatedNodes(parent, space);
  if (!updated.ok()) return updated.status();
  const std::vector<Node>& nodes = *updated;
  PairCollector pairs(nodes, space);
  if (absl::Status s = ParentEdges(parent, nodes, space, stop, &pairs); !s.ok()) return s;
  if (absl::Status s = FreshPairs(nodes, stop, &pairs); !s.ok()) return s;
  if (absl::Status s = KeptPairsAcrossClears(nodes, space, stop, &pairs); !s.ok()) return s;

  const size_t n = nodes.size();
  std::vector<uint32_t> edge_start(n + 1, 0);
  for (const auto& [a, b] : pairs.pairs()) {
    ++edge_start[a + 1];
    ++edge_start[b + 1];
  }
  for (size_t k = 1; k <= n; ++k) edge_start[k] += edge_start[k - 1];
  std::vector<uint32_t> edge_to(pairs.pairs().size() * 2);
  std::vector<uint32_t> fill(edge_start.begin(), edge_start.end() - 1);
  for (const auto& [a, b] : pairs.pairs()) {
    edge_to[fill[a]++] = b;
    edge_to[fill[b]++] = a;
  }
  for (size_t v = 0; v < n; ++v) {
    std::sort(edge_to.begin() + edge_start[v], edge_to.begin() + edge_start[v + 1]);
  }
  std::vector<Vec2> pos(n);
  std::vector<uint8_t> quads(n);
  for (size_t v = 0; v < n; ++v) {
    pos[v] = nodes[v].pos;
    quads[v] = nodes[v].quadrant;
  }
  return VisibilityGraph::FromParts(std::move(pos), std::move(quads), std::move(edge_start),
                                    std::move(edge_to));
}

}  // namespace dpnav::planning_internal
