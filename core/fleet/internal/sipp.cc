#include "core/fleet/internal/sipp.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "absl/container/flat_hash_map.h"

namespace dpnav::fleet_internal {

ReservationTable::ReservationTable(const Box& bounds, double max_radius) : bounds_(bounds) {
  const double extent = std::max({bounds.Width(), bounds.Height(), 1e-9});
  // Cells four times the widest clearance (but at most 256 a side): a query
  // then looks at the 3 x 3 cells around each sample of its move.
  const double clearance = 2 * max_radius + kClearanceMargin;
  cell_ = std::max(4 * clearance, extent / 256);
  // Samples (of insertions and of queries) are half a cell apart, so each
  // point of a segment is within a quarter cell of one of its samples.
  grow_ = static_cast<int>(std::ceil((clearance + 0.5 * cell_) / cell_));
  nx_ = std::max(1, static_cast<int>(std::ceil(bounds.Width() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(bounds.Height() / cell_)));
  cells_.resize(static_cast<size_t>(nx_) * ny_);
  cell_stamp_.assign(cells_.size(), 0);
}

void ReservationTable::Clear() {
  for (int c : touched_cells_) cells_[c].clear();
  touched_cells_.clear();
  segments_.clear();
  stamp_.clear();
}

void ReservationTable::CellsAlong(const Vec2& p, const Vec2& q, int grow, std::vector<int>* cells) {
  cells->clear();
  if (++cell_epoch_ == 0) {
    std::fill(cell_stamp_.begin(), cell_stamp_.end(), 0);
    cell_epoch_ = 1;
  }
  // Samples at most half a cell apart: every point of p-q is within a
  // quarter cell of one, which the neighbourhood `grow` accounts for.
  const int n = 1 + static_cast<int>(std::ceil((q - p).norm() / (0.5 * cell_)));
  for (int k = 0; k <= n; ++k) {
    const Vec2 s = p + (q - p) * (static_cast<double>(k) / n);
    const int ix =
        std::clamp(static_cast<int>(std::floor((s.x() - bounds_.min.x()) / cell_)), 0, nx_ - 1);
    const int iy =
        std::clamp(static_cast<int>(std::floor((s.y() - bounds_.min.y()) / cell_)), 0, ny_ - 1);
    for (int y = std::max(0, iy - grow); y <= std::min(ny_ - 1, iy + grow); ++y) {
      for (int x = std::max(0, ix - grow); x <= std::min(nx_ - 1, ix + grow); ++x) {
        const int c = y * nx_ + x;
        if (cell_stamp_[c] == cell_epoch_) continue;
        cell_stamp_[c] = cell_epoch_;
        cells->push_back(c);
      }
    }
  }
}

void ReservationTable::Add(int robot, const TimedPath& path, double radius) {
  if (path.empty()) return;
  auto insert = [&](const TimedSegment& seg) {
    const int id = static_cast<int>(segments_.size());
    segments_.push_back(seg);
    stamp_.push_back(0);
    CellsAlong(seg.a, seg.b, 0, &scratch_cells_);
    for (int c : scratch_cells_) {
      if (cells_[c].empty()) touched_cells_.push_back(c);
      cells_[c].push_back(id);
    }
  };
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (path[k + 1].t <= path[k].t) continue;
    insert({path[k].p, path[k + 1].p, path[k].t, path[k + 1].t, radius, robot});
  }
  insert({path.back().p, path.back().p, path.back().t, kForever, radius, robot});
}

template <typename F>
void ReservationTable::ForNear(const Vec2& p, const Vec2& q, F&& f) {
  if (segments_.empty()) return;
  CellsAlong(p, q, grow_, &scratch_cells_);
  if (++epoch_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    epoch_ = 1;
  }
  for (int c : scratch_cells_) {
    for (int id : cells_[c]) {
      if (stamp_[id] == epoch_) continue;
      stamp_[id] = epoch_;
      f(id);
    }
  }
}

std::vector<Interval> ReservationTable::SafeIntervals(const Vec2& v, double radius) {
  std::vector<Interval> unsafe;
  ForNear(v, v, [&](int id) {
    const TimedSegment& seg = segments_[id];
    double lo, hi;
    if (PointConflict(v, radius + seg.radius + kClearanceMargin, seg, &lo, &hi)) {
      unsafe.push_back({lo, hi});
    }
  });
  std::sort(unsafe.begin(), unsafe.end(),
            [](const Interval& a, const Interval& b) { return a.lo < b.lo; });
  std::vector<Interval> safe;
  double free_from = 0;
  size_t k = 0;
  while (k < unsafe.size()) {
    // Merge conflicts that overlap or touch (a robot passing from one of its
    // segments to the next is one conflict).
    double lo = unsafe[k].lo, hi = unsafe[k].hi;
    for (++k; k < unsafe.size() && unsafe[k].lo <= hi; ++k) hi = std::max(hi, unsafe[k].hi);
    if (lo >= free_from) safe.push_back({free_from, lo});
    free_from = std::max(free_from, hi);
    if (free_from == kForever) return safe;
  }
  safe.push_back({free_from, kForever});
  return safe;
}

void ReservationTable::NearMove(const Vec2& p, const Vec2& q, double dur, double s_min,
                                double s_max, std::vector<int>* near) {
  near->clear();
  ForNear(p, q, [&](int id) {
    const TimedSegment& seg = segments_[id];
    if (seg.t1 >= s_min && seg.t0 <= s_max + dur) near->push_back(id);
  });
}

double ReservationTable::EarliestDeparture(const Vec2& p, const Vec2& q, double dur, double radius,
                                           double s_min, double s_max) {
  std::vector<int> near;
  NearMove(p, q, dur, s_min, s_max, &near);
  return EarliestDepartureAmong(near, p, q, dur, radius, s_min, s_max);
}

double ReservationTable::EarliestDepartureAmong(const std::vector<int>& near, const Vec2& p,
                                                const Vec2& q, double dur, double radius,
                                                double s_min, double s_max) const {
  double s = s_min;
  // Blocked departures against one segment form an interval, and s only
  // grows, so each segment is skipped at most once.
  for (bool moved = true; moved;) {
    moved = false;
    for (int id : near) {
      const TimedSegment& seg = segments_[id];
      const double clearance = radius + seg.radius + kClearanceMargin;
      if (ClosestApproach(p, q, s, dur, seg) >= clearance) continue;
      if (seg.t1 == kForever) return kForever;  // Parked for ever in the way.
      double bad = s;
      double good = seg.t1 + std::max(1e-9, 1e-12 * std::abs(seg.t1));
      for (int it = 0; it < 64 && good - bad > 1e-10 * (1 + std::abs(good)); ++it) {
        const double mid = 0.5 * (bad + good);
        if (ClosestApproach(p, q, mid, dur, seg) < clearance) {
          bad = mid;
        } else {
          good = mid;
        }
      }
      s = good;
      if (s > s_max) return kForever;
      moved = true;
    }
  }
  return s;
}

namespace {

struct State {
  int node;
  int interval;
  double g;
  int parent;
  double depart;  // From the parent's node.
};

// One robot's A* over (roadmap node, safe interval) states, the heuristic
// being the robot's travel time to its goal with no one else about.
class SafeIntervalSearch {
 public:
  SafeIntervalSearch(const Roadmap& roadmap, const RobotSearch& search, ReservationTable& table,
                     const StopCondition& stop)
      : roadmap_(roadmap), search_(search), table_(table), stop_(stop), h_(*search.to_goal) {}

  SearchResult Run(TimedPath* path) {
    const std::vector<Interval>& start_iv = IntervalsOf(search_.start);
    if (start_iv.empty() || start_iv[0].lo > 0) return SearchResult::kNoPath;
    states_.push_back({search_.start, 0, 0.0, -1, 0.0});
    index_[Key(search_.start, 0)] = 0;
    open_.push({h_[search_.start] / search_.speed, 0.0, 0});
    std::vector<char> closed;
    int64_t expansions = 0;
    while (!open_.empty()) {
      auto [f, neg_g, id] = open_.top();
      open_.pop();
      const State cur = states_[id];
      if (-neg_g > cur.g) continue;  // Stale entry.
      if (static_cast<size_t>(id) < closed.size() && closed[id]) continue;
      if (closed.size() <= static_cast<size_t>(id)) closed.resize(states_.size(), 0);
      closed[id] = 1;
      const Interval here = IntervalsOf(cur.node)[cur.interval];
      if (cur.node == search_.goal && here.hi == kForever) {
        TracePath(id, path);
        return SearchResult::kFound;
      }
      if (++expansions % 128 == 0 && stop_.ShouldStop()) return SearchResult::kStopped;
      if (search_.max_expansions > 0 && expansions > search_.max_expansions) {
        return SearchResult::kExhausted;
      }
      Expand(id, cur, here);
    }
    return SearchResult::kNoPath;
  }

 private:
  using Item = std::tuple<double, double, int>;  // f, -g (later first on ties), state.

  static uint64_t Key(int node, int interval) {
    return (static_cast<uint64_t>(node) << 32) | static_cast<uint32_t>(interval);
  }

  // Safe intervals are computed on first use: most nodes are never reached.
  const std::vector<Interval>& IntervalsOf(int v) {
    auto it = intervals_.find(v);
    if (it == intervals_.end()) {
      it = intervals_.emplace(v, table_.SafeIntervals(roadmap_.node(v), search_.radius)).first;
    }
    return it->second;
  }

  // The path from the start to state `id`, with a wait wherever the robot
  // departs later than it arrived.
  void TracePath(int id, TimedPath* path) const {
    std::vector<int> chain;
    for (int s = id; s >= 0; s = states_[s].parent) chain.push_back(s);
    std::reverse(chain.begin(), chain.end());
    path->clear();
    for (size_t k = 0; k < chain.size(); ++k) {
      const State& st = states_[chain[k]];
      path->push_back({roadmap_.node(st.node), st.g});
      if (k + 1 < chain.size() && states_[chain[k + 1]].depart > st.g) {
        path->push_back({roadmap_.node(st.node), states_[chain[k + 1]].depart});
      }
    }
  }

  // Opens or improves every safe interval of every neighbour that the robot
  // can reach from `cur` while staying within its interval `here`.
  void Expand(int id, const State& cur, const Interval& here) {
    const Vec2 pv = roadmap_.node(cur.node);
    for (const Roadmap::Edge& e : roadmap_.edges(cur.node)) {
      if (h_[e.to] == kForever) continue;
      const double dur = e.length / search_.speed;
      const Vec2 pu = roadmap_.node(e.to);
      const std::vector<Interval>& ivs = IntervalsOf(e.to);
      bool looked_up = false;
      for (size_t j = 0; j < ivs.size(); ++j) {
        const Interval J = ivs[j];
        if (J.hi < cur.g + dur) continue;
        if (J.lo > here.hi + dur) break;
        const double dmin = std::max(cur.g, J.lo - dur);
        const double dmax = std::min(here.hi, J.hi - dur);
        if (dmin > dmax) continue;
        if (!looked_up) {
          // Every window of this move lies in [cur.g, here.hi].
          table_.NearMove(pv, pu, dur, cur.g, here.hi, &near_);
          looked_up = true;
        }
        const double dep =
            table_.EarliestDepartureAmong(near_, pv, pu, dur, search_.radius, dmin, dmax);
        if (dep == kForever) continue;
        Relax(e.to, static_cast<int>(j), id, dep, dep + dur);
      }
    }
  }

  // Arriving at (node, interval) at `arr`, having left the parent at `dep`.
  void Relax(int node, int interval, int parent, double dep, double arr) {
    auto [it, inserted] = index_.try_emplace(Key(node, interval), states_.size());
    if (inserted) {
      states_.push_back({node, interval, arr, parent, dep});
    } else {
      State& st = states_[it->second];
      if (arr >= st.g) return;
      st.g = arr;
      st.parent = parent;
      st.depart = dep;
    }
    open_.push({arr + h_[node] / search_.speed, -arr, it->second});
  }

  const Roadmap& roadmap_;
  const RobotSearch& search_;
  ReservationTable& table_;
  const StopCondition& stop_;
  const std::vector<double>& h_;
  absl::flat_hash_map<int, std::vector<Interval>> intervals_;
  std::vector<State> states_;
  absl::flat_hash_map<uint64_t, int> index_;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open_;
  std::vector<int> near_;  // Scratch: reservations near the move being tried.
};

}  // namespace

SearchResult SearchRobot(const Roadmap& roadmap, const RobotSearch& search, ReservationTable& table,
                         const StopCondition& stop, TimedPath* path) {
  return SafeIntervalSearch(roadmap, search, table, stop).Run(path);
}

}  // namespace dpnav::fleet_internal
