// Test oracles that do not use core/collision.cc: an independent, exact
// implementation of the collision semantics of core/collision.h, a path
// validator built on it, shortest path lengths by an unpruned search over
// every corner, grid connectivity by BFS, and seeded generators of random
// rectangle worlds, grids and free points for property tests.
//
// The semantics re-implemented here (core/collision.h): the blocked set is
// the union of the closed obstacles (boxes, or blocked cells) and the map's
// outside. A point is free when it lies in the map's closed bounds, not in
// the interior of that union and not at a pinch (two pieces of it touching
// only diagonally); a segment is free when all its points are. Both kinds of
// map are checked the same way, as a lattice of blocked and free cells: a
// grid's own cells, or for a rectangle world the cells between all box edges
// (coordinate compression), so that touching boxes form one wall without
// any reference to seams. A point on a cell edge is blocked when both cells
// beside it are, a vertex when all four cells around it are or when two
// diagonal ones alone are.
//
// Everything is exact: orientation signs use error-free double expansions
// (fma), and grid lattice coordinates are compared exactly (a point is on a
// grid line only when it equals origin + k * resolution). Slow by design
// (every obstacle, every cell near a segment); meant for small maps.
//
// All functions are pure and thread-safe.
#ifndef DPNAV_TESTS_TESTING_BRUTE_FORCE_H_
#define DPNAV_TESTS_TESTING_BRUTE_FORCE_H_

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "absl/status/status.h"
#include "core/planning/geometry.h"
#include "core/planning/map.h"

namespace dpnav::testing {

// Exact sign of the orientation of (a, b, c): +1 when c is left of a->b,
// -1 right, 0 collinear.
int ExactOrientation(const Vec2& a, const Vec2& b, const Vec2& c);

bool BrutePointFree(const Map& map, const Vec2& p);
bool BruteSegmentFree(const Map& map, const Vec2& a, const Vec2& b);

// OK when `path` has at least one point, all of them finite, and every point
// and segment is free by the brute-force test; FAILED_PRECONDITION naming the
// first offending point or segment otherwise.
absl::Status IsValidPath(const Map& map, const Polyline& path);

// Grids: whether two free points are connected in the free space (BFS over
// edge-adjacent free cells; each point joins the free cells whose closure
// holds it). False when either point is not free.
bool GridConnected(const OccupancyGrid& grid, const Vec2& a, const Vec2& b);

// The length of the shortest free path between two points, by brute force:
// every obstacle corner that is a free point (grids: every free vertex
// touching a blocked cell) is a node, every pair of nodes and the ends are
// tested with BruteSegmentFree, Dijkstra. No tangency or other pruning, so
// it shares nothing with core/visibility_graph.cc. O(n^2) segment tests when
// built; for small maps. Keeps a reference to `map`, which must outlive it.
class BruteShortestPaths {
 public:
  explicit BruteShortestPaths(const Map& map);

  // -1 when there is no free path (or an end is not free).
  double Length(const Vec2& s, const Vec2& t) const;

 private:
  void Add(const Vec2& p);
  const Map& map_;
  std::vector<Vec2> pts_;
  std::vector<char> vis_;
};

struct RandomRectOptions {
  double min_size = 20, max_size = 100;  // The world's width and height.
  int min_obstacles = 1, max_obstacles = 12;
  double min_box = 2, max_box = 30;  // Box sides, before clipping.
  // Coordinates are multiples of `lattice` (0: continuous), so boxes touch,
  // overlap and share corners.
  double lattice = 1;
  double border_probability = 0.15;  // Per box side: snap it onto the map border.
  // Walls from pieces: per box, the chance that it is split into 2 to 4
  // touching parts, and that a box touching it only at a corner is added.
  double split_probability = 0.25;
  double corner_contact_probability = 0.15;
};
RectWorld RandomRectWorld(uint64_t seed, const RandomRectOptions& options = {});

struct RandomGridOptions {
  int min_size = 3, max_size = 20;               // Width and height, in cells.
  double min_density = 0.05, max_density = 0.4;  // Single blocked cells.
  int max_blobs = 4;                             // Extra blocked rectangles of random size.
  double resolution = 1;
  Vec2 origin{0, 0};
};
OccupancyGrid RandomGrid(uint64_t seed, const RandomGridOptions& options = {});

// A random free point of `map` (by the brute-force test): a mix of
// continuous points, lattice points, obstacle corners and points on obstacle
// edges and the map's border. nullopt when nothing free was found.
std::optional<Vec2> RandomFreePoint(const Map& map, std::mt19937_64& rng);

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_BRUTE_FORCE_H_
