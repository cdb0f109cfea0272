#include "core/fleet/fleet.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <variant>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/fleet/internal/roadmap.h"
#include "core/fleet/internal/sipp.h"

namespace dpnav {

using fleet_internal::kForever;
using fleet_internal::ReservationTable;
using fleet_internal::Roadmap;
using fleet_internal::RobotSearch;
using fleet_internal::SearchResult;

absl::string_view RobotOutcomeName(RobotOutcome outcome) {
  switch (outcome) {
    case RobotOutcome::kOk:
      return "OK";
    case RobotOutcome::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case RobotOutcome::kStartOutsideMap:
      return "START_OUTSIDE_MAP";
    case RobotOutcome::kGoalOutsideMap:
      return "GOAL_OUTSIDE_MAP";
    case RobotOutcome::kStartOccupied:
      return "START_OCCUPIED";
    case RobotOutcome::kGoalOccupied:
      return "GOAL_OCCUPIED";
    case RobotOutcome::kNoPath:
      return "NO_PATH";
    case RobotOutcome::kNoConflictFreePath:
      return "NO_CONFLICT_FREE_PATH";
    case RobotOutcome::kNotPlanned:
      return "NOT_PLANNED";
    case RobotOutcome::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
    case RobotOutcome::kCancelled:
      return "CANCELLED";
  }
  return "UNKNOWN";
}

namespace {

double MsSince(absl::Time t0) { return absl::ToDoubleMilliseconds(absl::Now() - t0); }

RobotOutcome StopOutcome(const StopCondition& stop) {
  return stop.Check() == StopReason::kCancelled ? RobotOutcome::kCancelled
                                                : RobotOutcome::kDeadlineExceeded;
}

// One robot as the search sees it.
struct Plannable {
  int index;  // Into the caller's robots.
  const Roadmap* roadmap;
  RobotSearch search;
  std::vector<double> to_goal;
};

// One priority order's outcome: the paths of the robots planned (in order)
// until the first that failed.
struct Attempt {
  std::vector<std::pair<int, TimedPath>> planned;  // (plannable index, path).
  int failed = -1;                                 // Plannable index, or -1.
  SearchResult failure = SearchResult::kFound;
  double sum = 0;
  bool complete = false;
};

Attempt RunOrder(const std::vector<int>& order, std::vector<Plannable>& robots,
                 ReservationTable& table, double bound, const StopCondition& stop) {
  Attempt a;
  table.Clear();
  for (int k : order) {
    Plannable& r = robots[k];
    TimedPath path;
    const SearchResult res = fleet_internal::SearchRobot(*r.roadmap, r.search, table, stop, &path);
    if (res != SearchResult::kFound) {
      a.failed = k;
      a.failure = res;
      return a;
    }
    a.sum += path.back().t;
    table.Add(k, path, r.search.radius);
    a.planned.emplace_back(k, std::move(path));
    // Later robots only add to the sum: an order already worse than the
    // best one is given up.
    if (a.sum >= bound) {
      a.failure = SearchResult::kExhausted;
      return a;
    }
  }
  a.complete = true;
  return a;
}

// What the checks that need no roadmap leave: the distinct radii (sorted) of
// the robots that passed them, one roadmap each.
struct RadiusSet {
  std::vector<double> radii;
  double max_radius = 0;
};

// Marks each robot whose input is bad or whose start or goal lies outside the
// map; the rest give their radius to the set.
RadiusSet CheckRobotsWithoutRoadmap(absl::Span<const FleetRobot> robots, const Box& bounds,
                                    double extent, FleetResult& result) {
  RadiusSet set;
  for (size_t k = 0; k < robots.size(); ++k) {
    const FleetRobot& r = robots[k];
    RobotPlan& out = result.robots[k];
    if (!IsFinite(r.start) || !IsFinite(r.goal) || !std::isfinite(r.radius) || r.radius < 0 ||
        r.radius > extent || !std::isfinite(r.speed) || r.speed <= 0) {
      out.outcome = RobotOutcome::kInvalidArgument;
      out.message = "start, goal, radius (0 to the map's extent) and speed (> 0) must be finite";
    } else if (!bounds.ContainsClosed(r.start)) {
      out.outcome = RobotOutcome::kStartOutsideMap;
    } else if (!bounds.ContainsClosed(r.goal)) {
      out.outcome = RobotOutcome::kGoalOutsideMap;
    } else {
      set.radii.push_back(r.radius);
      set.max_radius = std::max(set.max_radius, r.radius);
    }
  }
  std::sort(set.radii.begin(), set.radii.end());
  set.radii.erase(std::unique(set.radii.begin(), set.radii.end()), set.radii.end());
  return set;
}

// A step of the planning that ended every robot still unplanned.
struct FleetFailure {
  RobotOutcome outcome;
  std::string message;
};

// One roadmap per radius; every robot's start and goal are extra points of
// each (places to wait and to step aside).
std::variant<std::vector<std::unique_ptr<Roadmap>>, FleetFailure> BuildRoadmaps(
    const Map& map, absl::Span<const FleetRobot> robots, const std::vector<double>& radii,
    double extent, const FleetOptions& options, const StopCondition& stop) {
  std::vector<Vec2> extra;
  for (const FleetRobot& r : robots) {
    extra.push_back(r.start);
    extra.push_back(r.goal);
  }
  double lattice = options.lattice_spacing;
  if (lattice == 0) {
    const auto* grid = std::get_if<OccupancyGrid>(&map);
    lattice = grid != nullptr ? grid->resolution : extent / 128;
  }
  std::vector<std::unique_ptr<Roadmap>> roadmaps;
  for (double radius : radii) {
    auto rm = Roadmap::Build(map, radius, extra, lattice, stop);
    if (!rm.ok()) {
      const RobotOutcome outcome =
          absl::IsDeadlineExceeded(rm.status()) ? RobotOutcome::kDeadlineExceeded
          : absl::IsCancelled(rm.status())      ? RobotOutcome::kCancelled
                                                : RobotOutcome::kInvalidArgument;
      return FleetFailure{outcome, absl::StrCat("roadmap: ", rm.status().message())};
    }
    roadmaps.push_back(*std::move(rm));
  }
  return roadmaps;
}

// Places each remaining robot on the roadmap of its radius and marks those
// that cannot reach their goal even alone; the others are returned for the
// priority search, their search.to_goal not yet set (the vector still moves).
std::variant<std::vector<Plannable>, FleetFailure> PlaceOnRoadmaps(
    absl::Span<const FleetRobot> robots, const std::vector<double>& radii,
    const std::vector<std::unique_ptr<Roadmap>>& roadmaps, const FleetOptions& options,
    const StopCondition& stop, FleetResult& result) {
  std::vector<Plannable> plannable;
  for (size_t k = 0; k < robots.size(); ++k) {
    RobotPlan& out = result.robots[k];
    if (out.outcome != RobotOutcome::kNotPlanned) continue;
    const FleetRobot& r = robots[k];
    const size_t which = std::lower_bound(radii.begin(), radii.end(), r.radius) - radii.begin();
    const Roadmap* rm = roadmaps[which].get();
    const int s = rm->extra_node(2 * k), g = rm->extra_node(2 * k + 1);
    if (s < 0) {
      out.outcome = RobotOutcome::kStartOccupied;
      continue;
    }
    if (g < 0) {
      out.outcome = RobotOutcome::kGoalOccupied;
      continue;
    }
    auto dist = rm->DistancesFrom(g, stop);
    if (!dist.ok()) return FleetFailure{StopOutcome(stop), std::string(dist.status().message())};
    if ((*dist)[s] == kForever) {
      out.outcome = RobotOutcome::kNoPath;
      out.message = "no path even alone";
      continue;
    }
    Plannable p;
    p.index = static_cast<int>(k);
    p.roadmap = rm;
    p.to_goal = *std::move(dist);
    p.search.start = s;
    p.search.goal = g;
    p.search.radius = r.radius;
    p.search.speed = r.speed;
    p.search.max_expansions = options.max_expansions_per_robot;
    plannable.push_back(std::move(p));
  }
  return plannable;
}

// Tries priority orders until one is optimal, or the limits or the stop
// condition end the search: longest single-robot travel time first; after a
// failure the robot that failed goes first; after a success (or repeated
// failures), a random order. Returns the best complete attempt, or else the
// partial one that planned the most robots.
class OrderSearch {
 public:
  OrderSearch(std::vector<Plannable>& plannable, const Box& bounds, double max_radius,
              const FleetOptions& options, const StopCondition& stop, absl::Time t0,
              FleetResult& result)
      : plannable_(plannable),
        options_(options),
        stop_(stop),
        t0_(t0),
        result_(result),
        n_(static_cast<int>(plannable.size())),
        rng_(options.seed),
        table_(bounds, max_radius) {}

  Attempt Run() {
    std::vector<int> order = FirstOrder();
    // Sum of single-robot travel times: no order can do better.
    double alone_sum = 0;
    for (int k = 0; k < n_; ++k) alone_sum += AloneTime(k);
    double permutations = 1;
    for (int k = 2; k <= n_ && permutations < 1e9; ++k) permutations *= k;
    std::set<std::vector<int>> tried;
    int failures_in_row = 0;
    while (n_ > 0) {
      if (options_.max_orders > 0 && result_.orders_tried >= options_.max_orders) break;
      if (static_cast<double>(tried.size()) >= permutations) break;
      if (stop_.ShouldStop()) break;
      if (!tried.insert(order).second) {
        std::shuffle(order.begin(), order.end(), rng_);
        continue;
      }
      ++result_.orders_tried;
      Attempt a = RunOrder(order, plannable_, table_, have_best_ ? best_.sum : kForever, stop_);
      if (a.complete) {
        KeepIfBest(std::move(a));
        failures_in_row = 0;
        if (best_.sum <= alone_sum * (1 + 1e-12)) break;  // Optimal.
        std::shuffle(order.begin(), order.end(), rng_);
        continue;
      }
      if (!have_best_ && a.failed >= 0 &&
          (best_partial_.failed < 0 || a.planned.size() > best_partial_.planned.size())) {
        best_partial_ = a;
      }
      if (a.failure == SearchResult::kStopped) break;
      if (a.failure == SearchResult::kExhausted && a.failed < 0) {
        std::shuffle(order.begin(), order.end(), rng_);  // Pruned by the bound.
        continue;
      }
      NextOrderAfterFailure(a.failed, order, failures_in_row);
    }
    return have_best_ ? std::move(best_) : std::move(best_partial_);
  }

 private:
  double AloneTime(int k) const {
    const Plannable& p = plannable_[k];
    return p.to_goal[p.search.start] / p.search.speed;
  }

  std::vector<int> FirstOrder() const {
    std::vector<int> order(n_);
    std::iota(order.begin(), order.end(), 0);
    if (!options_.given_order_first) {
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return AloneTime(a) > AloneTime(b); });
    }
    return order;
  }

  void KeepIfBest(Attempt a) {
    if (have_best_ && !(a.sum < best_.sum)) return;
    if (!have_best_) result_.first_solution_ms = MsSince(t0_);
    if (have_best_) ++result_.improvements;
    best_ = std::move(a);
    have_best_ = true;
  }

  // The robot that failed goes first, unless it already was or failures
  // repeat too often: then a random order.
  void NextOrderAfterFailure(int failed, std::vector<int>& order, int& failures_in_row) {
    ++failures_in_row;
    if (failures_in_row <= n_ && order[0] != failed) {
      order.erase(std::find(order.begin(), order.end(), failed));
      order.insert(order.begin(), failed);
    } else {
      failures_in_row = 0;
      std::shuffle(order.begin(), order.end(), rng_);
    }
  }

  std::vector<Plannable>& plannable_;
  const FleetOptions& options_;
  const StopCondition& stop_;
  const absl::Time t0_;
  FleetResult& result_;
  const int n_;
  std::mt19937_64 rng_;
  ReservationTable table_;
  Attempt best_;
  bool have_best_ = false;
  Attempt best_partial_;
};

// Writes each plannable robot's outcome from the chosen attempt.
void RecordOutcomes(const Attempt& chosen, const std::vector<Plannable>& plannable,
                    const StopCondition& stop, FleetResult& result) {
  const int n = static_cast<int>(plannable.size());
  std::vector<char> done(n, 0);
  for (const auto& [k, path] : chosen.planned) {
    RobotPlan& out = result.robots[plannable[k].index];
    out.outcome = RobotOutcome::kOk;
    out.path = path;
    out.arrival = path.back().t;
    done[k] = 1;
  }
  for (int k = 0; k < n; ++k) {
    if (done[k]) continue;
    RobotPlan& out = result.robots[plannable[k].index];
    if (chosen.failed < 0) {
      out.outcome = StopOutcome(stop);  // Stopped before any order ran.
    } else if (k == chosen.failed && chosen.failure == SearchResult::kStopped) {
      out.outcome = StopOutcome(stop);
    } else if (k == chosen.failed) {
      out.outcome = RobotOutcome::kNoConflictFreePath;
      out.message = absl::StrCat("no conflict-free path in the ", result.orders_tried,
                                 " priority orders tried");
    } else {
      out.outcome = RobotOutcome::kNotPlanned;
      out.message = "an earlier robot of the best priority order found no path";
    }
  }
}

void SumUp(FleetResult& result, size_t robot_count) {
  for (const RobotPlan& r : result.robots) {
    if (r.outcome != RobotOutcome::kOk) continue;
    ++result.solved_robots;
    result.sum_of_costs += r.arrival;
    result.makespan = std::max(result.makespan, r.arrival);
  }
  result.solved = result.solved_robots == static_cast<int>(robot_count);
}

}  // namespace

FleetResult PlanFleet(const Map& map, absl::Span<const FleetRobot> robots,
                      const FleetOptions& options, const StopCondition& stop) {
  const absl::Time t0 = absl::Now();
  FleetResult result;
  result.robots.resize(robots.size());
  for (size_t k = 0; k < robots.size(); ++k) result.robots[k].id = robots[k].id;
  auto fail_all = [&](RobotOutcome outcome, const std::string& message) {
    for (RobotPlan& r : result.robots) {
      if (r.outcome == RobotOutcome::kNotPlanned) {
        r.outcome = outcome;
        r.message = message;
      }
    }
    result.message = message;
    result.total_ms = MsSince(t0);
    return result;
  };
  if (robots.size() > kMaxFleetRobots) {
    return fail_all(RobotOutcome::kInvalidArgument,
                    absl::StrCat("at most ", kMaxFleetRobots, " robots per fleet"));
  }
  if (absl::Status st = ValidateMap(map); !st.ok()) {
    return fail_all(RobotOutcome::kInvalidArgument, std::string(st.message()));
  }
  const Box bounds = MapBounds(map);
  const double extent = std::max(bounds.Width(), bounds.Height());
  const RadiusSet radius_set = CheckRobotsWithoutRoadmap(robots, bounds, extent, result);
  auto roadmaps = BuildRoadmaps(map, robots, radius_set.radii, extent, options, stop);
  if (const auto* f = std::get_if<FleetFailure>(&roadmaps)) return fail_all(f->outcome, f->message);
  auto placed = PlaceOnRoadmaps(robots, radius_set.radii,
                                std::get<std::vector<std::unique_ptr<Roadmap>>>(roadmaps), options,
                                stop, result);
  if (const auto* f = std::get_if<FleetFailure>(&placed)) return fail_all(f->outcome, f->message);
  std::vector<Plannable>& plannable = std::get<std::vector<Plannable>>(placed);
  for (Plannable& p : plannable) p.search.to_goal = &p.to_goal;
  result.roadmap_ms = MsSince(t0);

  const Attempt chosen =
      OrderSearch(plannable, bounds, radius_set.max_radius, options, stop, t0, result).Run();
  RecordOutcomes(chosen, plannable, stop, result);
  SumUp(result, robots.size());
  result.total_ms = MsSince(t0);
  return result;
}

}  // namespace dpnav
