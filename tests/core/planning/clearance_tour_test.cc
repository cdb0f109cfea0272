// PlanTourWithClearance against the test's own geometry: the regions visited
// in order by a closed-form segment/ellipse test written here, the path
// checked against the boxes by dense sampling, the distance to the obstacles
// and the border computed here (exactly per segment: a vertex of one of the
// two convex sets is nearest), and a lattice flood fill over points at least
// c from everything telling where the free space is narrower than 2c.
#include "core/planning/clearance_tour.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <vector>

#include "absl/time/time.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"
#include "testing/clearance_worlds.h"

namespace dpnav {
namespace {

double ToSegment(const Vec2& q, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((q - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - q).norm();
}

// The least distance of segment a-b (free: it does not enter a box) to the
// boxes and the border: the border's at an end, a box's at an end or a corner.
double SegmentDistance(const RectWorld& w, const Vec2& a, const Vec2& b) {
  double d = std::min(testing::RectDistance(w, a), testing::RectDistance(w, b));
  for (const Box& o : w.obstacles) {
    for (const Vec2& q : {o.min, o.max, Vec2(o.min.x(), o.max.y()), Vec2(o.max.x(), o.min.y())}) {
      d = std::min(d, ToSegment(q, a, b));
    }
  }
  return d;
}

// Inside the open interior of a box or outside the plane.
bool Blocked(const RectWorld& w, const Vec2& p) {
  if (p.x() < 0 || p.y() < 0 || p.x() > w.width || p.y() > w.height) return true;
  for (const Box& o : w.obstacles) {
    if (p.x() > o.min.x() && p.x() < o.max.x() && p.y() > o.min.y() && p.y() < o.max.y()) {
      return true;
    }
  }
  return false;
}

// How many of `regions` the path passes in order: per segment the interval
// of t in [0, 1] inside the ellipse (a quadratic in t), taken at or after the
// previous region's point.
int VisitedInOrder(const Polyline& path, const std::vector<DeviationRegion>& regions) {
  size_t k = 0;
  for (size_t i = 0; i + 1 < path.size() && k < regions.size(); ++i) {
    double from = 0;
    while (k < regions.size()) {
      const DeviationRegion& r = regions[k];
      const Vec2 u = path[i] - r.centre, d = path[i + 1] - path[i];
      const double ux = u.x() / r.rx, uy = u.y() / r.ry, dx = d.x() / r.rx, dy = d.y() / r.ry;
      const double qa = dx * dx + dy * dy, qb = 2 * (ux * dx + uy * dy);
      const double qc = ux * ux + uy * uy - (1 + 1e-9);
      double t0 = 0, t1 = 1;
      if (qa == 0) {
        if (qc > 0) break;
      } else {
        const double disc = qb * qb - 4 * qa * qc;
        if (disc < 0) break;
        t0 = std::max(0.0, (-qb - std::sqrt(disc)) / (2 * qa));
        t1 = std::min(1.0, (-qb + std::sqrt(disc)) / (2 * qa));
      }
      if (t0 > t1 || t1 < from) break;
      from = std::max(from, t0);
      ++k;
    }
  }
  return static_cast<int>(k);
}

// Components of the lattice (spacing h) of points at least c from
// everything, 8-connected; -1 for the other points.
struct Lattice {
  double h = 0;
  int nx = 0, ny = 0;
  std::vector<int> label;

  Lattice(const RectWorld& w, double c, double spacing) : h(spacing) {
    nx = static_cast<int>(w.width / h) + 1;
    ny = static_cast<int>(w.height / h) + 1;
    label.assign(nx * ny, -2);
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        if (testing::RectDistance(w, Vec2(i * h, j * h)) < c) label[j * nx + i] = -1;
      }
    }
    int next = 0;
    for (int k = 0; k < nx * ny; ++k) {
      if (label[k] == -2) Fill(k, next++);
    }
  }

  void Fill(int seed, int id) {
    std::queue<int> q;
    q.push(seed);
    label[seed] = id;
    while (!q.empty()) {
      const int k = q.front();
      q.pop();
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const int a = k % nx + di, b = k / nx + dj;
          if (a < 0 || b < 0 || a >= nx || b >= ny || label[b * nx + a] != -2) continue;
          label[b * nx + a] = id;
          q.push(b * nx + a);
        }
      }
    }
  }

  // The component of the c-free lattice point nearest p (within 2h), or -1.
  int At(const Vec2& p) const {
    int best = -1;
    double best_d = 2 * h;
    const int i0 = static_cast<int>(std::round(p.x() / h)),
              j0 = static_cast<int>(std::round(p.y() / h));
    for (int j = j0 - 2; j <= j0 + 2; ++j) {
      for (int i = i0 - 2; i <= i0 + 2; ++i) {
        if (i < 0 || j < 0 || i >= nx || j >= ny || label[j * nx + i] < 0) continue;
        const double d = (Vec2(i * h, j * h) - p).norm();
        if (d <= best_d) best_d = d, best = label[j * nx + i];
      }
    }
    return best;
  }
};

// A 120 x 60 plane: a wall at x in [58, 62] with one gap at y in [28, 32]
// (4 wide), and a pillar [25, 35] x [20, 40] in the left room (the ways
// around it 20 wide).
RectWorld GapWorld() {
  RectWorld w;
  w.width = 120;
  w.height = 60;
  w.obstacles.push_back({Vec2(58, 0), Vec2(62, 28)});
  w.obstacles.push_back({Vec2(58, 32), Vec2(62, 60)});
  w.obstacles.push_back({Vec2(25, 20), Vec2(35, 40)});
  return w;
}

DeviationRegion Disc(double x, double y, double r) { return {Vec2(x, y), r, r}; }

// Start left of the pillar, a waypoint behind it, two in the right room, the
// goal there too: the tour must pass the gap once.
TourRequest GapTour() {
  TourRequest t;
  t.start = Vec2(10, 30);
  t.waypoints = {Disc(45, 30, 3), Disc(90, 50, 3), Disc(100, 10, 3)};
  t.goal = Disc(110, 50, 2);
  return t;
}

bool InPassage(const std::vector<ClearancePassage>& f, size_t segment) {
  for (const ClearancePassage& p : f) {
    if (static_cast<int>(segment) >= p.first_vertex && static_cast<int>(segment) < p.last_vertex) {
      return true;
    }
  }
  return false;
}

// Dense samples of every segment: none blocked; the least distance outside
// the passages.
double CheckFreeAndLeastOutside(const RectWorld& w, const ClearanceTourResult& r) {
  const Polyline& path = r.tour.path;
  double outside = 1e300;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    EXPECT_TRUE(testing::BruteSegmentFree(w, path[i], path[i + 1]));
    const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).norm() / 0.01)));
    for (int k = 0; k <= n; ++k) {
      const Vec2 p = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n);
      EXPECT_FALSE(Blocked(w, p)) << p.transpose();
    }
    if (!InPassage(r.fallbacks, i)) {
      outside = std::min(outside, SegmentDistance(w, path[i], path[i + 1]));
    }
  }
  return outside;
}

std::vector<DeviationRegion> AllRegions(const TourRequest& t) {
  std::vector<DeviationRegion> regions = t.waypoints;
  regions.push_back(t.goal);
  return regions;
}

TEST(ClearanceTourTest, OnlyTheGapFallsBackAndEveryRegionIsVisited) {
  const RectWorld w = GapWorld();
  const double c = 5;
  const TourRequest tour = GapTour();
  const testing::ClearanceMaps m = testing::PrepareForClearance(w, c);
  const Lattice lattice(w, c, 0.25);
  ASSERT_NE(lattice.At(tour.start), lattice.At(tour.goal.centre));  // The gap is needed.
  auto r = PlanTourWithClearance(*m.base, *m.grown, tour, c);
  ASSERT_TRUE(r.ok()) << r.status();
  ASSERT_TRUE(r->tour.ok()) << r->tour.message;
  const Polyline& path = r->tour.path;
  EXPECT_EQ(path.front(), tour.start);
  EXPECT_EQ(VisitedInOrder(path, AllRegions(tour)), 4);
  EXPECT_EQ(r->tour.reached, 3);
  EXPECT_NEAR(r->tour.length, PathLength(path), 1e-9);
  EXPECT_GE(CheckFreeAndLeastOutside(w, *r), c - 1e-6);
  ASSERT_GE(r->fallbacks.size(), 1u);
  double passage_length = 0;
  for (const ClearancePassage& p : r->fallbacks) {
    ASSERT_LT(p.first_vertex, p.last_vertex);
    ASSERT_LT(p.last_vertex, static_cast<int>(path.size()));
    EXPECT_EQ(p.from, path[p.first_vertex]);
    EXPECT_EQ(p.to, path[p.last_vertex]);
    double least = 1e300;
    for (int v = p.first_vertex; v < p.last_vertex; ++v) {
      least = std::min(least, SegmentDistance(w, path[v], path[v + 1]));
      passage_length += (path[v + 1] - path[v]).norm();
    }
    EXPECT_NEAR(p.clearance, least, 1e-6);
    EXPECT_LT(p.clearance, c);
    // It joins two parts of the space with c that are not connected: where
    // the free space is narrower than 2c.
    EXPECT_GE(lattice.At(p.from), 0);
    EXPECT_GE(lattice.At(p.to), 0);
    EXPECT_NE(lattice.At(p.from), lattice.At(p.to));
  }
  // The passages are the gap's stretch, not the tour: the wall is 4 thick
  // and the grown wall 14, so a few times that at most.
  EXPECT_LT(passage_length, 40);
  EXPECT_GT(PathLength(path), 4 * passage_length);
}

// What the whole-tour fallback gave (the tour on the map itself): it hugs
// the pillar's corners, keeping less than c in the wide left room, where the
// stitched tour keeps c.
TEST(ClearanceTourTest, TheWideRoomKeepsCWhereTheWholeTourFallbackDidNot) {
  const RectWorld w = GapWorld();
  const double c = 5;
  const TourRequest tour = GapTour();
  const testing::ClearanceMaps m = testing::PrepareForClearance(w, c);
  const TourResult whole = PlanTour(*m.base, tour);
  ASSERT_TRUE(whole.ok());
  auto r = PlanTourWithClearance(*m.base, *m.grown, tour, c);
  ASSERT_TRUE(r.ok() && r->tour.ok());
  // The left room: x < 50 (the grown wall starts at 53).
  auto least_left = [&](const Polyline& path) {
    double least = 1e300;
    for (size_t i = 0; i + 1 < path.size(); ++i) {
      const int n = std::max(1, static_cast<int>(std::ceil((path[i + 1] - path[i]).norm() / 0.01)));
      for (int k = 0; k <= n; ++k) {
        const Vec2 p = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n);
        if (p.x() < 50) least = std::min(least, testing::RectDistance(w, p));
      }
    }
    return least;
  };
  EXPECT_LT(least_left(whole.path), 1e-6);
  EXPECT_GE(least_left(r->tour.path), c - 1e-6);
}

TEST(ClearanceTourTest, AnUnreachableWaypointKeepsThePartialTour) {
  const RectWorld w = GapWorld();
  const double c = 5;
  TourRequest tour = GapTour();
  tour.waypoints[2] = {Vec2(30, 30), 0, 0};  // Inside the pillar.
  const testing::ClearanceMaps m = testing::PrepareForClearance(w, c);
  auto r = PlanTourWithClearance(*m.base, *m.grown, tour, c);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->tour.outcome, PlanOutcome::kNoPath);
  EXPECT_EQ(r->tour.reached, 2);
  const std::vector<DeviationRegion> first_two(tour.waypoints.begin(), tour.waypoints.begin() + 2);
  EXPECT_EQ(VisitedInOrder(r->tour.path, first_two), 2);
  EXPECT_GE(CheckFreeAndLeastOutside(w, *r), c - 1e-6);
  EXPECT_GE(r->fallbacks.size(), 1u);
}

TEST(ClearanceTourTest, AWideWayNeedsNoFallback) {
  RectWorld w = GapWorld();
  w.obstacles[1].min = Vec2(58, 45);  // The gap is now y in [28, 45].
  const double c = 5;
  const TourRequest tour = GapTour();
  const testing::ClearanceMaps m = testing::PrepareForClearance(w, c);
  auto r = PlanTourWithClearance(*m.base, *m.grown, tour, c);
  ASSERT_TRUE(r.ok() && r->tour.ok());
  EXPECT_TRUE(r->fallbacks.empty());
  EXPECT_EQ(VisitedInOrder(r->tour.path, AllRegions(tour)), 4);
  EXPECT_GE(CheckFreeAndLeastOutside(w, *r), c - 1e-6);
}

TEST(ClearanceTourTest, StoppedIsTheTourOutcome) {
  const RectWorld w = GapWorld();
  const testing::ClearanceMaps m = testing::PrepareForClearance(w, 5);
  const StopCondition expired(absl::InfinitePast(), nullptr);
  auto r = PlanTourWithClearance(*m.base, *m.grown, GapTour(), 5, expired);
  if (r.ok()) {
    EXPECT_EQ(r->tour.outcome, PlanOutcome::kDeadlineExceeded);
    EXPECT_TRUE(r->fallbacks.empty());
  } else {
    EXPECT_EQ(r.status().code(), absl::StatusCode::kDeadlineExceeded);
  }
  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  auto c = PlanTourWithClearance(*m.base, *m.grown, GapTour(), 5, cancelled);
  if (c.ok()) {
    EXPECT_EQ(c->tour.outcome, PlanOutcome::kCancelled);
  } else {
    EXPECT_EQ(c.status().code(), absl::StatusCode::kCancelled);
  }
}

TEST(ClearanceTourTest, BadClearanceIsInvalidArgument) {
  const RectWorld w = GapWorld();
  const testing::ClearanceMaps m = testing::PrepareForClearance(w, 5);
  for (double c : {0.0, -1.0, std::nan("")}) {
    EXPECT_EQ(PlanTourWithClearance(*m.base, *m.grown, GapTour(), c).status().code(),
              absl::StatusCode::kInvalidArgument);
  }
}

}  // namespace
}  // namespace dpnav
