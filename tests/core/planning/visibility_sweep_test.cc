// The grid visibility graph built by the row sweep (internal/visibility_sweep.h)
// against all-pairs tests: every pair of grid corners that is tangent at both
// ends, tested with the brute-force segment test. The graph must hold exactly
// those pairs, with their lengths.
#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/planning/collision.h"
#include "core/planning/internal/visibility_tangent.h"
#include "core/planning/visibility_graph.h"
#include "gtest/gtest.h"
#include "testing/brute_force.h"

namespace dpnav {
namespace {

using Edge = std::tuple<double, double, double, double>;  // a.x, a.y, b.x, b.y with a < b.

Edge Key(const Vec2& a, const Vec2& b) {
  if (std::make_pair(b.x(), b.y()) < std::make_pair(a.x(), a.y())) return Key(b, a);
  return {a.x(), a.y(), b.x(), b.y()};
}

// The corners: vertices with exactly one of their four cells blocked (the
// map's outside blocked), and that cell's quadrant.
std::vector<std::pair<Vec2, uint8_t>> Corners(const OccupancyGrid& g) {
  std::vector<std::pair<Vec2, uint8_t>> out;
  for (int j = 0; j <= g.height; ++j) {
    for (int i = 0; i <= g.width; ++i) {
      const bool ne = g.Blocked(i, j), nw = g.Blocked(i - 1, j);
      const bool sw = g.Blocked(i - 1, j - 1), se = g.Blocked(i, j - 1);
      if (ne + nw + sw + se != 1) continue;
      const uint8_t q = ne ? 1 : nw ? 2 : sw ? 4 : 8;
      out.emplace_back(g.CellBox(i, j).min, q);
    }
  }
  return out;
}

std::set<Edge> BruteEdges(const OccupancyGrid& g) {
  const auto corners = Corners(g);
  std::set<Edge> edges;
  for (size_t a = 0; a < corners.size(); ++a) {
    for (size_t b = a + 1; b < corners.size(); ++b) {
      const Vec2 u = corners[b].first - corners[a].first;
      if (!planning_internal::Taut(corners[a].second, u) ||
          !planning_internal::Taut(corners[b].second, -u)) {
        continue;
      }
      if (testing::BruteSegmentFree(g, corners[a].first, corners[b].first)) {
        edges.insert(Key(corners[a].first, corners[b].first));
      }
    }
  }
  return edges;
}

void ExpectSameAsBruteForce(const OccupancyGrid& g, const std::string& what) {
  SCOPED_TRACE(what);
  auto checker = MakeCollisionChecker(g);
  auto graph = VisibilityGraph::Build(g, *checker);
  ASSERT_TRUE(graph.ok()) << graph.status();
  ASSERT_EQ(graph->num_nodes(), Corners(g).size());
  std::set<Edge> got;
  const auto& nodes = graph->nodes();
  for (uint32_t v = 0; v < nodes.size(); ++v) {
    for (uint32_t e = graph->edge_start()[v]; e < graph->edge_start()[v + 1]; ++e) {
      const Vec2& w = nodes[graph->edge_to()[e]];
      EXPECT_EQ(graph->edge_len()[e], (w - nodes[v]).norm());
      got.insert(Key(nodes[v], w));
    }
  }
  const std::set<Edge> want = BruteEdges(g);
  EXPECT_EQ(got.size(), want.size());
  std::vector<Edge> missing, extra;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(),
                      std::back_inserter(missing));
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
  for (const Edge& e : missing) {
    ADD_FAILURE() << "missing edge (" << std::get<0>(e) << "," << std::get<1>(e) << ")-("
                  << std::get<2>(e) << "," << std::get<3>(e) << ")";
  }
  for (const Edge& e : extra) {
    ADD_FAILURE() << "extra edge (" << std::get<0>(e) << "," << std::get<1>(e) << ")-("
                  << std::get<2>(e) << "," << std::get<3>(e) << ")";
  }
  EXPECT_EQ(graph->num_edges(), want.size());
}

TEST(VisibilitySweepTest, RandomGridsMatchAllPairsTests) {
  for (uint64_t seed = 1; seed <= 120; ++seed) {
    testing::RandomGridOptions o{.min_size = 2, .max_size = 26};
    if (seed % 3 == 0) o.max_density = 0.15;  // Long sight lines.
    if (seed % 5 == 0) {
      o.resolution = 0.5;
      o.origin = Vec2(-2, 3);
    }
    ExpectSameAsBruteForce(testing::RandomGrid(seed, o), "seed " + std::to_string(seed));
    if (HasFatalFailure()) return;
  }
}

// Sparse single cells on a lattice: many collinear corners, rays grazing
// several cells in a row, and diagonal pinches between touching cells.
TEST(VisibilitySweepTest, CollinearCornersAndPinches) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 40; ++k) {
    OccupancyGrid g;
    g.name = "lattice";
    g.width = 6 + static_cast<int>(rng() % 20);
    g.height = 6 + static_cast<int>(rng() % 20);
    g.blocked.assign(static_cast<size_t>(g.width) * g.height, 0);
    const int step = 1 + static_cast<int>(rng() % 3);
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        const bool on_lattice = i % step == 0 && j % step == 0;
        if ((on_lattice && rng() % 3 != 0) || rng() % 17 == 0) g.blocked[j * g.width + i] = 1;
      }
    }
    ExpectSameAsBruteForce(g, "lattice " + std::to_string(k));
    if (HasFatalFailure()) return;
  }
}

TEST(VisibilitySweepTest, EmptyAndFullRows) {
  OccupancyGrid g;
  g.name = "rows";
  g.width = 12;
  g.height = 9;
  g.blocked.assign(static_cast<size_t>(g.width) * g.height, 0);
  ExpectSameAsBruteForce(g, "empty");
  for (int i = 0; i < g.width; ++i) g.blocked[4 * g.width + i] = i != 5;  // A wall with one gap.
  g.blocked[1 * g.width + 2] = g.blocked[7 * g.width + 9] = 1;
  ExpectSameAsBruteForce(g, "wall with a gap");
}

}  // namespace
}  // namespace dpnav
