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
  // Per robot: its checks that need no roadmap.
  std::vector<double> radii;
  double max_radius = 0;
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
      radii.push_back(r.radius);
      max_radius = std::max(max_radius, r.radius);
    }
  }
  std::sort(radii.begin(), radii.end());
  radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
  // One roadmap per radius; every robot's start and goal are extra points of
  // each (places to wait and to step aside).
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
      return fail_all(outcome, absl::StrCat("roadmap: ", rm.status().message()));
    }
    roadmaps.push_back(*std::move(rm));
  }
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
    if (!dist.ok()) return fail_all(StopOutcome(stop), std::string(dist.status().message()));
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
  for (Plannable& p : plannable) p.search.to_goal = &p.to_goal;
  result.roadmap_ms = MsSince(t0);

  // Priority orders: longest single-robot travel time first; after a failure
  // the robot that failed goes first; after a success (or repeated
  // failures), a random order.
  const int n = static_cast<int>(plannable.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto alone = [&](int k) {
    const Plannable& p = plannable[k];
    return p.to_goal[p.search.start] / p.search.speed;
  };
  if (!options.given_order_first) {
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return alone(a) > alone(b); });
  }
  // Sum of single-robot travel times: no order can do better.
  double alone_sum = 0;
  for (int k = 0; k < n; ++k) alone_sum += alone(k);
  double permutations = 1;
  for (int k = 2; k <= n && permutations < 1e9; ++k) permutations *= k;
  std::set<std::vector<int>> tried;
  std::mt19937_64 rng(options.seed);
  ReservationTable table(bounds, max_radius);
  Attempt best;
  bool have_best = false;
  Attempt best_partial;
  int failures_in_row = 0;
  while (n > 0) {
    if (options.max_orders > 0 && result.orders_tried >= options.max_orders) break;
    if (static_cast<double>(tried.size()) >= permutations) break;
    if (stop.ShouldStop()) break;
    if (!tried.insert(order).second) {
      std::shuffle(order.begin(), order.end(), rng);
      continue;
    }
    ++result.orders_tried;
    Attempt a = RunOrder(order, plannable, table, have_best ? best.sum : kForever, stop);
    if (a.complete) {
      if (!have_best || a.sum < best.sum) {
        if (!have_best) result.first_solution_ms = MsSince(t0);
        if (have_best) ++result.improvements;
        best = std::move(a);
        have_best = true;
      }
      failures_in_row = 0;
      if (best.sum <= alone_sum * (1 + 1e-12)) break;  // Optimal.
      std::shuffle(order.begin(), order.end(), rng);
      continue;
    }
    if (!have_best && a.failed >= 0 &&
        (best_partial.failed < 0 || a.planned.size() > best_partial.planned.size())) {
      best_partial = a;
    }
    if (a.failure == SearchResult::kStopped) break;
    if (a.failure == SearchResult::kExhausted && a.failed < 0) {
      std::shuffle(order.begin(), order.end(), rng);  // Pruned by the bound.
      continue;
    }
    ++failures_in_row;
    if (failures_in_row <= n && order[0] != a.failed) {
      order.erase(std::find(order.begin(), order.end(), a.failed));
      order.insert(order.begin(), a.failed);
    } else {
      failures_in_row = 0;
      std::shuffle(order.begin(), order.end(), rng);
    }
  }
  const Attempt& chosen = have_best ? best : best_partial;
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
  for (const RobotPlan& r : result.robots) {
    if (r.outcome != RobotOutcome::kOk) continue;
    ++result.solved_robots;
    result.sum_of_costs += r.arrival;
    result.makespan = std::max(result.makespan, r.arrival);
  }
  result.solved = result.solved_robots == static_cast<int>(robots.size());
  result.total_ms = MsSince(t0);
  return result;
}

}  // namespace dpnav
