// PlanTour against an independent oracle: on small random rectangle worlds
// and grids, the optimum over a fine sampling of every deviation region
// (centre, 128 boundary points, and the points of the previous region's
// sampling that lie inside it), each leg the brute-force shortest path
// (corners of the blocked set joined by tests/testing's BruteSegmentFree,
// Dijkstra; nothing shared with core/planning), joined by a DP over the
// regions in order. The tour must be valid by the brute-force checker, pass
// every region in order (checked here in closed form, apart from core's own
// test), end at the goal, and be no longer than 1.003 times the sampled
// optimum nor shorter than it minus the sampling's error bound.
#include "core/planning/tour.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

using ::dpnav::testing::BrutePointFree;
using ::dpnav::testing::BruteSegmentFree;
using ::dpnav::testing::IsValidPath;

constexpr int kOracleSamples = 128;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The test's own ellipse test: (dx/rx)^2 + (dy/ry)^2 <= 1 with slack.
bool InEllipse(const DeviationRegion& r, const Vec2& p, double slack = 1e-7) {
  if (r.rx == 0) return (p - r.centre).norm() <= slack * (1 + r.centre.norm());
  const double dx = (p.x() - r.centre.x()) / r.rx, dy = (p.y() - r.centre.y()) / r.ry;
  return dx * dx + dy * dy <= 1 + slack;
}

// Regions passed in order: per segment, the first parameter t >= the last
// pass with a point inside, found by sampling each segment finely plus the
// closest point of the segment to the centre (a chord through a disc or a
// grazing touch is then never missed for these sizes).
int PassedInOrder(const Polyline& path, const std::vector<DeviationRegion>& regions) {
  size_t k = 0;
  for (size_t i = 0; i + 1 < path.size() && k < regions.size(); ++i) {
    const Vec2 a = path[i], b = path[i + 1];
    std::vector<double> ts;
    constexpr int kSteps = 4000;
    for (int s = 0; s <= kSteps; ++s) ts.push_back(static_cast<double>(s) / kSteps);
    double t = 0;
    while (k < regions.size()) {
      std::vector<double> cand = ts;
      const Vec2 d = b - a;
      if (d.squaredNorm() > 0) {
        // The closest point to the centre in the ellipse's metric.
        const Vec2 r = regions[k].rx == 0 ? Vec2(1, 1) : Vec2(regions[k].rx, regions[k].ry);
        const Vec2 u = (a - regions[k].centre).cwiseQuotient(r), w = d.cwiseQuotient(r);
        cand.push_back(std::clamp(-u.dot(w) / w.squaredNorm(), 0.0, 1.0));
      }
      std::sort(cand.begin(), cand.end());
      bool found = false;
      for (double c : cand) {
        if (c >= t && InEllipse(regions[k], a + c * d)) {
          t = c;
          found = true;
          break;
        }
      }
      if (!found) break;
      ++k;
    }
  }
  return static_cast<int>(k);
}

// Brute-force shortest paths from many sources to many targets.
class Oracle {
 public:
  explicit Oracle(const Map& map) : map_(map) {
    if (const auto* w = std::get_if<RectWorld>(&map)) {
      for (const Box& b : w->obstacles) {
        for (const Vec2& c :
             {b.min, Vec2(b.max.x(), b.min.y()), b.max, Vec2(b.min.x(), b.max.y())}) {
          Add(c);
        }
      }
    } else {
      const auto& g = std::get<OccupancyGrid>(map);
      for (int j = 0; j <= g.height; ++j) {
        for (int i = 0; i <= g.width; ++i) {
          if (g.Blocked(i - 1, j - 1) || g.Blocked(i, j - 1) || g.Blocked(i - 1, j) ||
              g.Blocked(i, j)) {
            Add(g.origin + Vec2(i * g.resolution, j * g.resolution));
          }
        }
      }
    }
    const size_t n = corners_.size();
    vis_.assign(n * n, 0);
    for (size_t a = 0; a < n; ++a) {
      for (size_t b = a + 1; b < n; ++b) {
        vis_[a * n + b] = vis_[b * n + a] = BruteSegmentFree(map_, corners_[a], corners_[b]);
      }
    }
  }

  // d[i][j]: shortest free path from sources[i] to targets[j] (kInf: none).
  std::vector<std::vector<double>> Lengths(const std::vector<Vec2>& sources,
                                           const std::vector<Vec2>& targets) const {
    const size_t n = corners_.size();
    std::vector<std::vector<char>> tvis(targets.size(), std::vector<char>(n));
    for (size_t j = 0; j < targets.size(); ++j) {
      for (size_t c = 0; c < n; ++c) tvis[j][c] = BruteSegmentFree(map_, targets[j], corners_[c]);
    }
    std::vector<std::vector<double>> out(sources.size(), std::vector<double>(targets.size(), kInf));
    for (size_t i = 0; i < sources.size(); ++i) {
      std::vector<double> dist(n, kInf);
      std::vector<char> done(n, 0);
      for (size_t c = 0; c < n; ++c) {
        if (BruteSegmentFree(map_, sources[i], corners_[c]))
          dist[c] = (corners_[c] - sources[i]).norm();
      }
      for (size_t it = 0; it < n; ++it) {
        size_t v = n;
        for (size_t c = 0; c < n; ++c) {
          if (!done[c] && dist[c] < kInf && (v == n || dist[c] < dist[v])) v = c;
        }
        if (v == n) break;
        done[v] = 1;
        for (size_t w = 0; w < n; ++w) {
          if (vis_[v * n + w])
            dist[w] = std::min(dist[w], dist[v] + (corners_[w] - corners_[v]).norm());
        }
      }
      for (size_t j = 0; j < targets.size(); ++j) {
        double best = BruteSegmentFree(map_, sources[i], targets[j])
                          ? (targets[j] - sources[i]).norm()
                          : kInf;
        for (size_t c = 0; c < n; ++c) {
          if (tvis[j][c] && dist[c] < kInf)
            best = std::min(best, dist[c] + (targets[j] - corners_[c]).norm());
        }
        out[i][j] = best;
      }
    }
    return out;
  }

 private:
  void Add(const Vec2& p) {
    if (BrutePointFree(map_, p) &&
        std::find(corners_.begin(), corners_.end(), p) == corners_.end()) {
      corners_.push_back(p);
    }
  }
  const Map& map_;
  std::vector<Vec2> corners_;
  std::vector<char> vis_;
};

struct OracleTour {
  double length = kInf;
  double error_bound = 0;  // Sum over regions of the sampling's arc step.
};

OracleTour OracleOptimum(const Map& map, const Vec2& start,
                         const std::vector<DeviationRegion>& regions) {
  Oracle oracle(map);
  OracleTour out;
  std::vector<Vec2> layer = {start};
  std::vector<double> cost = {0};
  for (const DeviationRegion& r : regions) {
    std::vector<Vec2> next;
    if (r.rx == 0) {
      next.push_back(r.centre);
    } else {
      next.push_back(r.centre);
      for (int k = 0; k < kOracleSamples; ++k) {
        const double a = 2 * std::numbers::pi * k / kOracleSamples;
        next.push_back(r.centre + Vec2(r.rx * std::cos(a), r.ry * std::sin(a)));
      }
      out.error_bound += 2 * std::numbers::pi * std::max(r.rx, r.ry) / kOracleSamples;
      for (const Vec2& p : layer) {
        if (InEllipse(r, p, 0)) next.push_back(p);
      }
    }
    std::erase_if(next, [&](const Vec2& p) { return !BrutePointFree(map, p); });
    const auto d = oracle.Lengths(layer, next);
    std::vector<double> next_cost(next.size(), kInf);
    for (size_t i = 0; i < layer.size(); ++i) {
      for (size_t j = 0; j < next.size(); ++j) {
        next_cost[j] = std::min(next_cost[j], cost[i] + d[i][j]);
      }
    }
    layer = std::move(next);
    cost = std::move(next_cost);
  }
  for (double c : cost) out.length = std::min(out.length, c);
  return out;
}

DeviationRegion RandomRegion(const Map& map, std::mt19937_64& rng, double scale) {
  DeviationRegion r;
  std::optional<Vec2> p = testing::RandomFreePoint(map, rng);
  r.centre = p.value_or(Vec2(0, 0));
  switch (rng() % 3) {
    case 0:
      break;
    case 1:
      r.rx = r.ry = scale * (0.02 + 0.1 * (rng() % 1000) / 1000.0);
      break;
    default:
      r.rx = scale * (0.02 + 0.1 * (rng() % 1000) / 1000.0);
      r.ry = scale * (0.02 + 0.1 * (rng() % 1000) / 1000.0);
      break;
  }
  return r;
}

struct Stats {
  int tours = 0;
  int compared = 0;
  double ratio_sum = 0;
  double ratio_max = 0;
};

void CheckTours(const Map& map, uint64_t seed, int tours, Stats* stats) {
  auto prepared = PreparedMap::Create(map, {});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const Box b = MapBounds(map);
  const double scale = std::max(b.Width(), b.Height());
  std::mt19937_64 rng(seed);
  for (int t = 0; t < tours; ++t) {
    auto start = testing::RandomFreePoint(map, rng);
    auto goal = testing::RandomFreePoint(map, rng);
    if (!start || !goal) continue;
    TourRequest req;
    req.start = *start;
    req.goal.centre = *goal;
    const int n = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < n; ++k) req.waypoints.push_back(RandomRegion(map, rng, scale));
    const TourResult got = PlanTour(**prepared, req);
    std::vector<DeviationRegion> regions = req.waypoints;
    regions.push_back(req.goal);
    const OracleTour want = OracleOptimum(map, req.start, regions);
    ++stats->tours;
    SCOPED_TRACE(::testing::Message() << "seed " << seed << " tour " << t << ": " << got.message);
    if (want.length == kInf) {
      // The oracle's samples may all miss a region reachable only through a
      // sliver; PlanTour must then fail or give a valid tour.
      if (!got.ok()) continue;
    } else {
      ASSERT_TRUE(got.ok()) << PlanOutcomeName(got.outcome);
    }
    EXPECT_TRUE(IsValidPath(map, got.path).ok()) << IsValidPath(map, got.path);
    EXPECT_EQ(got.path.front(), req.start);
    EXPECT_LE((got.path.back() - req.goal.centre).norm(), 1e-9 * scale);
    EXPECT_EQ(PassedInOrder(got.path, regions), static_cast<int>(regions.size()));
    EXPECT_EQ(got.reached, n);
    EXPECT_NEAR(got.length, PathLength(got.path), 1e-9 * scale);
    if (want.length == kInf) continue;
    EXPECT_LE(got.length, want.length * 1.003 + 1e-9 * scale);
    EXPECT_GE(got.length, want.length - want.error_bound - 1e-9 * scale);
    ++stats->compared;
    const double ratio = want.length > 0 ? got.length / want.length : 1;
    stats->ratio_sum += ratio;
    stats->ratio_max = std::max(stats->ratio_max, ratio);
  }
}

TEST(TourTest, RandomRectWorldsMatchTheSampledOptimum) {
  Stats stats;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    testing::RandomRectOptions o;
    o.max_obstacles = 8;
    CheckTours(testing::RandomRectWorld(seed, o), seed, 3, &stats);
  }
  ASSERT_GT(stats.compared, 20);
  // Figures for the record; each tour is checked above.
  std::printf("rect tours %d compared %d mean ratio %.6f max %.6f\n", stats.tours, stats.compared,
              stats.ratio_sum / stats.compared, stats.ratio_max);
}

TEST(TourTest, RandomGridsMatchTheSampledOptimum) {
  Stats stats;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    testing::RandomGridOptions o;
    o.min_size = 6;
    o.max_size = 10;
    CheckTours(testing::RandomGrid(seed, o), 100 + seed, 3, &stats);
  }
  ASSERT_GT(stats.compared, 10);
  std::printf("grid tours %d compared %d mean ratio %.6f max %.6f\n", stats.tours, stats.compared,
              stats.ratio_sum / stats.compared, stats.ratio_max);
}

// Open plane, one disc off the straight line: the shortest tour touches the
// disc at the point where the two segments make equal angles with the
// normal; in closed form by symmetry here: start and goal mirror each other
// about x = 50, so the touch point is the disc's lowest point (50, 70) and
// the length 2 * hypot(40, 20).
TEST(TourTest, DiscOffTheLineIsTouchedAtItsNearestPoint) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  TourRequest req;
  req.start = Vec2(10, 50);
  req.goal.centre = Vec2(90, 50);
  req.waypoints.push_back({Vec2(50, 80), 10, 10});
  const TourResult got = PlanTour(**prepared, req);
  ASSERT_TRUE(got.ok()) << got.message;
  EXPECT_NEAR(got.length, 2 * std::hypot(40.0, 20.0), 1e-6);
  ASSERT_EQ(got.pass_points.size(), 2u);
  EXPECT_NEAR((got.pass_points[0] - Vec2(50, 70)).norm(), 0, 1e-3);
}

// A straight line through every region needs no bend at all.
TEST(TourTest, RegionsOnTheStraightLineCostNothing) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  w.obstacles.push_back({Vec2(40, 0), Vec2(60, 30)});
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  TourRequest req;
  req.start = Vec2(10, 50);
  req.goal.centre = Vec2(90, 50);
  req.waypoints.push_back({Vec2(30, 55), 6, 6});
  req.waypoints.push_back({Vec2(50, 45), 10, 6});
  req.waypoints.push_back({Vec2(70, 50), 0, 0});
  const TourResult got = PlanTour(**prepared, req);
  ASSERT_TRUE(got.ok()) << got.message;
  EXPECT_NEAR(got.length, 80, 1e-9);
  EXPECT_EQ(got.path.size(), 2u);
}

// The goal lies on the way to the waypoint: the tour passes it, turns at the
// waypoint and comes back; it ends at the goal only the second time.
TEST(TourTest, GoalPassedBeforeTheWaypointsDoesNotEndTheTour) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  TourRequest req;
  req.start = Vec2(10, 50);
  req.goal.centre = Vec2(50, 50);
  req.waypoints.push_back({Vec2(90, 50), 0, 0});
  const TourResult got = PlanTour(**prepared, req);
  ASSERT_TRUE(got.ok()) << got.message;
  EXPECT_NEAR(got.length, 120, 1e-9);
  EXPECT_EQ(got.path.back(), Vec2(50, 50));
  EXPECT_EQ(PassedInOrder(got.path, {req.waypoints[0], req.goal}), 2);
}

// A waypoint walled in: NO_PATH, the waypoints before it reached, the path
// ends in the last one reached.
TEST(TourTest, UnreachableWaypointGivesThePartialPath) {
  RectWorld w;
  w.width = 100;
  w.height = 100;
  // A closed room around (80, 80).
  w.obstacles.push_back({Vec2(70, 70), Vec2(90, 72)});
  w.obstacles.push_back({Vec2(70, 88), Vec2(90, 90)});
  w.obstacles.push_back({Vec2(70, 70), Vec2(72, 90)});
  w.obstacles.push_back({Vec2(88, 70), Vec2(90, 90)});
  w.obstacles.push_back({Vec2(20, 20), Vec2(40, 40)});
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  TourRequest req;
  req.start = Vec2(10, 10);
  req.goal.centre = Vec2(10, 90);
  req.waypoints.push_back({Vec2(50, 50), 5, 5});
  req.waypoints.push_back({Vec2(60, 20), 0, 0});
  req.waypoints.push_back({Vec2(80, 80), 3, 3});
  req.waypoints.push_back({Vec2(50, 90), 0, 0});
  const TourResult got = PlanTour(**prepared, req);
  EXPECT_EQ(got.outcome, PlanOutcome::kNoPath);
  EXPECT_EQ(got.reached, 2);
  ASSERT_GE(got.path.size(), 2u);
  EXPECT_TRUE(IsValidPath(w, got.path).ok());
  EXPECT_EQ(PassedInOrder(got.path, {req.waypoints[0], req.waypoints[1]}), 2);
  EXPECT_NEAR((got.path.back() - Vec2(60, 20)).norm(), 0, 1e-9);
  const OracleTour want = OracleOptimum(w, req.start, {req.waypoints[0], req.waypoints[1]});
  EXPECT_LE(got.length, want.length * 1.003);
  EXPECT_GE(got.length, want.length - want.error_bound - 1e-9);
}

TEST(TourTest, BadInputIsInvalidArgument) {
  RectWorld w;
  w.width = 10;
  w.height = 10;
  auto prepared = PreparedMap::Create(w, {});
  ASSERT_TRUE(prepared.ok());
  TourRequest base;
  base.start = Vec2(1, 1);
  base.goal.centre = Vec2(9, 9);
  auto outcome = [&](const TourRequest& r) { return PlanTour(**prepared, r).outcome; };
  TourRequest r = base;
  r.waypoints.push_back({Vec2(std::nan(""), 1), 0, 0});
  EXPECT_EQ(outcome(r), PlanOutcome::kInvalidArgument);
  r = base;
  r.waypoints.push_back({Vec2(5, 5), -1, -1});
  EXPECT_EQ(outcome(r), PlanOutcome::kInvalidArgument);
  r = base;
  r.waypoints.push_back({Vec2(5, 5), 1, 0});
  EXPECT_EQ(outcome(r), PlanOutcome::kInvalidArgument);
  r = base;
  r.waypoints.push_back({Vec2(5, 5), std::numeric_limits<double>::infinity(), 1});
  EXPECT_EQ(outcome(r), PlanOutcome::kInvalidArgument);
  r = base;
  r.waypoints.assign(kMaxTourWaypoints + 1, {Vec2(5, 5), 0, 0});
  EXPECT_EQ(outcome(r), PlanOutcome::kInvalidArgument);
  r = base;
  r.waypoints.assign(kMaxTourWaypoints, {Vec2(5, 5), 0, 0});
  EXPECT_EQ(outcome(r), PlanOutcome::kOk);
  r = base;
  r.start = Vec2(-1, 1);
  EXPECT_EQ(outcome(r), PlanOutcome::kStartOutsideMap);
}

}  // namespace
}  // namespace dpnav
