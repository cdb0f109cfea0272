// Tests of core/skeleton_graph.h: graph extraction on simple shapes, spur
// pruning, polylines free in the exact map, and skeleton paths that are valid
// (every segment free, by the checker and by an independent brute force)
// on random rectangle worlds, random grids, the paper worlds and MovingAI
// maps; stop conditions and concurrent queries.
#include "core/planning/skeleton_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/collision.h"
#include "core/planning/raster.h"
#include "testing/brute_force.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

// A grid from rows of '#' (blocked) and '.' (free); row 0 is the first string.
OccupancyGrid GridFromRows(const std::vector<std::string>& rows) {
  OccupancyGrid g;
  g.name = "test";
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '#' ? 1 : 0;
  return g;
}

OccupancyGrid FilledGrid(int w, int h, uint8_t blocked) {
  OccupancyGrid g;
  g.name = "grid";
  g.width = w;
  g.height = h;
  g.blocked.assign(static_cast<size_t>(w) * h, blocked);
  return g;
}

void Carve(OccupancyGrid* g, int i0, int j0, int i1, int j1) {  // Inclusive, frees.
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) g->blocked[j * g->width + i] = 0;
}

struct Built {
  Map map;
  std::unique_ptr<CollisionChecker> checker;
  Raster raster;
  SkeletonGraph graph;
};

Built BuildFor(const Map& map, const SkeletonOptions& opt = {}, double resolution = 0) {
  Built b;
  b.map = map;
  b.checker = MakeCollisionChecker(b.map);
  auto raster = RasterizeMap(b.map, resolution);
  EXPECT_TRUE(raster.ok()) << raster.status();
  b.raster = *raster;
  auto g = SkeletonGraph::Build(b.raster, *b.checker, opt);
  EXPECT_TRUE(g.ok()) << g.status();
  if (g.ok()) b.graph = std::move(g).value();
  return b;
}

// Structural invariants every graph must satisfy.
void CheckGraph(const Built& b) {
  const SkeletonGraph& g = b.graph;
  for (const auto& arc : g.arcs()) {
    ASSERT_LT(arc.from, g.num_vertices());
    ASSERT_LT(arc.to, g.num_vertices());
    ASSERT_GE(arc.polyline.size(), 2u);
    EXPECT_EQ(arc.polyline.front(), g.vertices()[arc.from]);
    EXPECT_EQ(arc.polyline.back(), g.vertices()[arc.to]);
    EXPECT_NEAR(arc.length, PathLength(arc.polyline), 1e-9 * (1 + arc.length));
    EXPECT_TRUE(b.checker->PathFree(arc.polyline)) << "arc polyline not free";
  }
  for (const Vec2& v : g.vertices()) EXPECT_TRUE(b.checker->PointFree(v));
}

void CheckPath(const Built& b, const Vec2& s, const Vec2& g, const Polyline& path) {
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), s);
  EXPECT_EQ(path.back(), g);
  EXPECT_TRUE(b.checker->PathFree(path)) << "segment " << b.checker->FirstBlockedSegment(path);
  if (s == g) {
    EXPECT_EQ(path.size(), 2u);  // [start, goal], even when they coincide.
  } else {
    for (size_t k = 1; k < path.size(); ++k) EXPECT_NE(path[k], path[k - 1]) << "duplicate point";
  }
  // And by the independent checker (rectangle worlds: grids of resolution
  // 0.05 put cell centres off the exact diagonals through vertices, which
  // the checker's line tolerance absorbs and the exact oracle does not).
  if (std::holds_alternative<RectWorld>(b.map)) {
    EXPECT_TRUE(testing::IsValidPath(b.map, path).ok()) << testing::IsValidPath(b.map, path);
  }
}

PlanOutcome Query(const Built& b, const Vec2& s, const Vec2& g, Polyline* path,
                  PlanCounters* counters = nullptr) {
  PlanCounters local;
  return b.graph.ShortestPath(s, g, *b.checker, {}, path, counters ? counters : &local);
}

TEST(SkeletonGraphTest, CorridorIsOneArc) {
  OccupancyGrid g = FilledGrid(50, 11, 1);
  Carve(&g, 1, 1, 48, 9);
  Built b = BuildFor(Map(g));
  CheckGraph(b);
  EXPECT_EQ(b.graph.num_vertices(), 2u);
  EXPECT_EQ(b.graph.num_arcs(), 1u);
  // The arc runs along the corridor's middle row (y = 5.5).
  for (const Vec2& p : b.graph.arcs()[0].polyline) EXPECT_NEAR(p.y(), 5.5, 1.01);
  EXPECT_GT(b.graph.arcs()[0].length, 30);
}

TEST(SkeletonGraphTest, CrossHasOneJunctionAndFourEnds) {
  OccupancyGrid g = FilledGrid(61, 61, 1);
  Carve(&g, 26, 1, 34, 59);  // Vertical corridor, 9 wide.
  Carve(&g, 1, 26, 59, 34);  // Horizontal corridor.
  Built b = BuildFor(Map(g));
  CheckGraph(b);
  EXPECT_EQ(b.graph.num_vertices(), 5u);
  EXPECT_EQ(b.graph.num_arcs(), 4u);
  int junctions = 0;
  for (uint32_t v = 0; v < b.graph.num_vertices(); ++v) {
    int deg = 0;
    for (const auto& a : b.graph.arcs()) deg += (a.from == v) + (a.to == v);
    if (deg == 4) {
      ++junctions;
      EXPECT_NEAR(b.graph.vertices()[v].x(), 30.5, 1.5);
      EXPECT_NEAR(b.graph.vertices()[v].y(), 30.5, 1.5);
    } else {
      EXPECT_EQ(deg, 1);
    }
  }
  EXPECT_EQ(junctions, 1);
}

TEST(SkeletonGraphTest, TeeHasThreeArcs) {
  OccupancyGrid g = FilledGrid(61, 40, 1);
  Carve(&g, 1, 1, 59, 9);    // Top corridor.
  Carve(&g, 26, 1, 34, 38);  // Stem.
  Built b = BuildFor(Map(g));
  CheckGraph(b);
  EXPECT_EQ(b.graph.num_vertices(), 4u);
  EXPECT_EQ(b.graph.num_arcs(), 3u);
}

TEST(SkeletonGraphTest, RingIsOneVertexWithALoop) {
  OccupancyGrid g = FilledGrid(40, 40, 1);
  Carve(&g, 2, 2, 37, 37);
  for (int j = 12; j <= 27; ++j)
    for (int i = 12; i <= 27; ++i) g.blocked[j * 40 + i] = 1;  // Island.
  Built b = BuildFor(Map(g));
  CheckGraph(b);
  ASSERT_EQ(b.graph.num_vertices(), 1u);
  ASSERT_EQ(b.graph.num_arcs(), 1u);
  EXPECT_EQ(b.graph.arcs()[0].from, b.graph.arcs()[0].to);
  // Around the island: from the left side to the right side.
  Polyline path;
  const Vec2 s(6.5, 20.5), t(33.5, 20.5);
  ASSERT_EQ(Query(b, s, t, &path), PlanOutcome::kOk);
  CheckPath(b, s, t, path);
  EXPECT_GT(PathLength(path), 27);
  EXPECT_LT(PathLength(path), 80);
  // Both on the same side of the loop: along the arc, not around the ring.
  const Vec2 s2(6.5, 8.5), t2(6.5, 31.5);
  ASSERT_EQ(Query(b, s2, t2, &path), PlanOutcome::kOk);
  CheckPath(b, s2, t2, path);
  EXPECT_LT(PathLength(path), 40);
}

TEST(SkeletonGraphTest, SpurPruningFollowsTheOption) {
  // A corridor with a short dead-end niche on one side.
  OccupancyGrid g = FilledGrid(60, 20, 1);
  Carve(&g, 1, 8, 58, 12);  // Corridor, 5 wide.
  Carve(&g, 29, 3, 31, 7);  // Niche above it.
  SkeletonOptions keep_all;
  keep_all.min_spur_length = 0;
  Built all = BuildFor(Map(g), keep_all);
  CheckGraph(all);
  EXPECT_EQ(all.graph.num_arcs(), 3u);
  EXPECT_EQ(all.graph.num_vertices(), 4u);
  SkeletonOptions prune;
  prune.min_spur_length = 10;
  Built pruned = BuildFor(Map(g), prune);
  CheckGraph(pruned);
  EXPECT_EQ(pruned.graph.num_arcs(), 1u);
  EXPECT_EQ(pruned.graph.num_vertices(), 2u);
  EXPECT_GE(pruned.graph.build_stats().spurs_pruned, 1u);
}

TEST(SkeletonGraphTest, TinyAndEmptyFreeSpace) {
  OccupancyGrid one = FilledGrid(5, 5, 1);
  Carve(&one, 2, 2, 2, 2);
  Built b = BuildFor(Map(one));
  EXPECT_EQ(b.graph.num_vertices(), 1u);
  EXPECT_EQ(b.graph.num_arcs(), 0u);
  Polyline path;
  EXPECT_EQ(Query(b, Vec2(2.2, 2.3), Vec2(2.8, 2.9), &path), PlanOutcome::kOk);
  Built none = BuildFor(Map(FilledGrid(6, 4, 1)));
  EXPECT_EQ(none.graph.num_vertices(), 0u);
  EXPECT_EQ(Query(none, Vec2(1, 1), Vec2(5, 3), &path), PlanOutcome::kNoPath);
}

TEST(SkeletonGraphTest, SeparateRoomsHaveNoPath) {
  OccupancyGrid g = FilledGrid(40, 20, 1);
  Carve(&g, 1, 1, 18, 18);
  Carve(&g, 21, 1, 38, 18);
  Built b = BuildFor(Map(g));
  CheckGraph(b);
  Polyline path;
  EXPECT_EQ(Query(b, Vec2(5.5, 5.5), Vec2(30.5, 15.5), &path), PlanOutcome::kNoPath);
  ASSERT_EQ(Query(b, Vec2(2.5, 2.5), Vec2(17.5, 17.5), &path), PlanOutcome::kOk);
}

TEST(SkeletonGraphTest, DiagonalPinchDoesNotConnect) {
  // Two rooms whose only contact is a corner where two blocked cells meet
  // diagonally: not connected under core/collision.h.
  std::vector<std::string> rows = {
      "############",  //
      "#.....######",  //
      "#.....######",  //
      "#.....######",  //
      "#.....######",  //
      "#.....######",  //
      "######......",  //
      "######......",  //
      "######......",  //
      "######......",  //
      "############",
  };
  rows[6][11] = '#';
  Built b = BuildFor(Map(GridFromRows(rows)));
  CheckGraph(b);
  Polyline path;
  EXPECT_EQ(Query(b, Vec2(2.5, 2.5), Vec2(9.5, 8.5), &path), PlanOutcome::kNoPath);
}

TEST(SkeletonGraphTest, PocketOutOfSightOfTheSkeletonIsReached) {
  // A dog-leg niche off a corridor, its spur pruned: from its far end no
  // skeleton pixel is in sight, so the start joins the skeleton by a walk
  // over free cells.
  // Corridor x = 1..48 (rows 1-3); the niche leaves it at x = 25 and turns
  // left at row 6 to x = 21.
  std::vector<std::string> rows(8, std::string(50, '#'));
  for (int j = 1; j <= 3; ++j)
    for (int i = 1; i <= 48; ++i) rows[j][i] = '.';
  rows[4][25] = rows[5][25] = '.';
  for (int i = 21; i <= 25; ++i) rows[6][i] = '.';
  SkeletonOptions opt;
  opt.min_spur_length = 20;
  Built b = BuildFor(Map(GridFromRows(rows)), opt);
  CheckGraph(b);
  Polyline path;
  const Vec2 s(21.5, 6.5), t(45.5, 1.5);
  ASSERT_EQ(Query(b, s, t, &path), PlanOutcome::kOk);
  CheckPath(b, s, t, path);
  ASSERT_EQ(Query(b, t, s, &path), PlanOutcome::kOk);
  CheckPath(b, t, s, path);
}

TEST(SkeletonGraphTest, PathAroundAWall) {
  RectWorld w;
  w.name = "wall";
  w.width = 100;
  w.height = 60;
  w.obstacles.push_back(Box{Vec2(45, 0), Vec2(55, 45)});
  Built b = BuildFor(Map(w), {}, 0.5);
  CheckGraph(b);
  Polyline path;
  PlanCounters ctr;
  const Vec2 s(20, 20), t(80, 20);
  ASSERT_EQ(Query(b, s, t, &path, &ctr), PlanOutcome::kOk);
  CheckPath(b, s, t, path);
  EXPECT_GT(ctr.expanded_nodes, 0u);
  EXPECT_GT(ctr.collision_checks, 0u);
  // Over the wall's top (y >= 45) and not absurdly long.
  double top = 0;
  for (const Vec2& p : path) top = std::max(top, p.y());
  EXPECT_GE(top, 45);
  EXPECT_LT(PathLength(path), 2.0 * (2 * std::hypot(30.0, 25.0) + 10));
  // A line of sight is answered directly.
  ASSERT_EQ(Query(b, Vec2(10, 10), Vec2(40, 50), &path), PlanOutcome::kOk);
  EXPECT_EQ(path.size(), 2u);
}

// Connected components of the raster's free cells (8-adjacency, pinch-aware).
std::vector<int> RasterComponents(const Raster& r) {
  std::vector<int> label(r.free.size(), -1);
  int n = 0;
  for (int s = 0; s < r.width * r.height; ++s) {
    if (!r.free[s] || label[s] >= 0) continue;
    std::vector<int> stack{s};
    label[s] = n;
    while (!stack.empty()) {
      int p = stack.back();
      stack.pop_back();
      int i = p % r.width, j = p / r.width;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (!r.Free(i + di, j + dj)) continue;
          if (di && dj && r.diagonal_pinch_blocked && !r.Free(i + di, j) && !r.Free(i, j + dj))
            continue;
          int q = (j + dj) * r.width + i + di;
          if (label[q] < 0) {
            label[q] = n;
            stack.push_back(q);
          }
        }
    }
    ++n;
  }
  return label;
}

std::string DebugDump(const Built& b, const Vec2& s, const Vec2& t) {
  const Raster& r = b.raster;
  std::vector<std::string> rows(r.height, std::string(r.width, '.'));
  for (int j = 0; j < r.height; ++j)
    for (int i = 0; i < r.width; ++i)
      if (!r.Free(i, j)) rows[j][i] = '#';
  for (const auto& a : b.graph.arcs())
    for (const Vec2& p : a.polyline) {
      int i, j;
      r.CellOf(p, &i, &j);
      rows[j][i] = 'o';
    }
  for (const Vec2& v : b.graph.vertices()) {
    int i, j;
    r.CellOf(v, &i, &j);
    rows[j][i] = 'V';
  }
  int i, j;
  r.CellOf(s, &i, &j);
  rows[j][i] = 'S';
  r.CellOf(t, &i, &j);
  rows[j][i] = 'G';
  std::string out;
  for (const auto& row : rows) out += row + "\n";
  return out;
}

// Random queries between free raster cell centres: every answer is valid, and
// cells in one raster component always get a path.
void CheckRandomQueries(const Built& b, std::mt19937* rng, int queries) {
  const Raster& r = b.raster;
  std::vector<int> comp = RasterComponents(r);
  std::vector<int> free_cells;
  for (int k = 0; k < r.width * r.height; ++k)
    if (r.free[k]) free_cells.push_back(k);
  if (free_cells.empty()) return;
  std::uniform_int_distribution<size_t> pick(0, free_cells.size() - 1);
  for (int q = 0; q < queries; ++q) {
    const int a = free_cells[pick(*rng)], c = free_cells[pick(*rng)];
    const Vec2 s = r.CellCenter(a % r.width, a / r.width);
    const Vec2 t = r.CellCenter(c % r.width, c / r.width);
    Polyline path;
    const PlanOutcome out = Query(b, s, t, &path);
    if (comp[a] == comp[c]) {
      ASSERT_EQ(out, PlanOutcome::kOk)
          << "query " << q << " from " << s.transpose() << " to " << t.transpose() << "\n"
          << DebugDump(b, s, t);
    }
    if (out == PlanOutcome::kOk) {
      CheckPath(b, s, t, path);
      EXPECT_GE(PathLength(path), (t - s).norm() * (1 - 1e-12));
    } else {
      ASSERT_EQ(out, PlanOutcome::kNoPath);
    }
  }
}

TEST(SkeletonGraphTest, RandomRectWorldsGiveValidPaths) {
  std::mt19937 rng(2026);
  for (int trial = 0; trial < 40; ++trial) {
    RectWorld w;
    w.name = "random";
    w.width = 100 + 100 * std::generate_canonical<double, 32>(rng);
    w.height = 60 + 100 * std::generate_canonical<double, 32>(rng);
    std::uniform_real_distribution<double> ux(-5, w.width), uy(-5, w.height), sz(1, 30);
    const int n = 3 + trial % 25;
    for (int k = 0; k < n; ++k) {
      Vec2 lo(ux(rng), uy(rng));
      w.obstacles.push_back(Box{lo, lo + Vec2(sz(rng), sz(rng))});
    }
    Built b = BuildFor(Map(w), {}, trial % 2 ? 0.0 : 1.0);
    CheckGraph(b);
    CheckRandomQueries(b, &rng, 25);
  }
}

TEST(SkeletonGraphTest, RandomGridsGiveValidPaths) {
  std::mt19937 rng(99);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 20 + trial % 41, h = 15 + (trial * 7) % 40;
    OccupancyGrid g = FilledGrid(w, h, 0);
    std::bernoulli_distribution coin(0.1 + 0.02 * (trial % 10));
    for (auto& c : g.blocked) c = coin(rng) ? 1 : 0;
    // Some wall segments, so there are corridors and rooms.
    std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1);
    for (int k = 0; k < 4; ++k) {
      const int i0 = x(rng), j0 = y(rng), len = 5 + k * 3;
      for (int t = 0; t < len; ++t) {
        const int i = k % 2 ? i0 : std::min(w - 1, i0 + t);
        const int j = k % 2 ? std::min(h - 1, j0 + t) : j0;
        g.blocked[j * w + i] = 1;
      }
    }
    g.resolution = trial % 3 == 0 ? 0.05 : 1.0;
    g.origin = trial % 3 == 0 ? Vec2(-1.5, 2.25) : Vec2(0, 0);
    Built b = BuildFor(Map(g));
    CheckGraph(b);
    CheckRandomQueries(b, &rng, 25);
  }
}

TEST(SkeletonGraphTest, StopConditions) {
  RectWorld w;
  w.name = "wall";
  w.width = 100;
  w.height = 60;
  w.obstacles.push_back(Box{Vec2(45, 0), Vec2(55, 45)});
  Built b = BuildFor(Map(w), {}, 0.5);
  const StopCondition past(absl::InfinitePast(), nullptr);
  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  auto status = SkeletonGraph::Build(b.raster, *b.checker, {}, past);
  EXPECT_EQ(status.status().code(), absl::StatusCode::kDeadlineExceeded);
  status = SkeletonGraph::Build(b.raster, *b.checker, {}, cancelled);
  EXPECT_EQ(status.status().code(), absl::StatusCode::kCancelled);
  Polyline path;
  PlanCounters ctr;
  // A long search is needed for the poll to fire: many small obstacles.
  RectWorld many;
  many.name = "many";
  many.width = 400;
  many.height = 400;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      many.obstacles.push_back(Box{Vec2(i * 20 + 5, j * 20 + 5), Vec2(i * 20 + 15, j * 20 + 15)});
  Built m = BuildFor(Map(many), {}, 1.0);
  const Vec2 s(2, 2), t(398, 398.5);
  EXPECT_EQ(m.graph.ShortestPath(s, t, *m.checker, past, &path, &ctr),
            PlanOutcome::kDeadlineExceeded);
  EXPECT_EQ(m.graph.ShortestPath(s, t, *m.checker, cancelled, &path, &ctr),
            PlanOutcome::kCancelled);
  ASSERT_EQ(m.graph.ShortestPath(s, t, *m.checker, {}, &path, &ctr), PlanOutcome::kOk);
  CheckPath(m, s, t, path);
}

TEST(SkeletonGraphTest, InvalidRasterIsRejected) {
  RectWorld w;
  w.width = 10;
  w.height = 10;
  RectCollisionChecker checker(w);
  Raster r;
  r.width = 4;
  r.height = 4;
  r.free.assign(15, 1);
  EXPECT_EQ(SkeletonGraph::Build(r, checker, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  r.free.assign(16, 1);
  SkeletonOptions bad;
  bad.attach_candidates = 0;
  EXPECT_EQ(SkeletonGraph::Build(r, checker, bad).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(SkeletonGraphTest, ConcurrentQueriesAgreeWithSerialOnes) {
  RectWorld many;
  many.name = "many";
  many.width = 300;
  many.height = 200;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0, 300), uy(0, 200), sz(3, 25);
  for (int k = 0; k < 60; ++k) {
    Vec2 lo(ux(rng), uy(rng));
    many.obstacles.push_back(Box{lo, lo + Vec2(sz(rng), sz(rng))});
  }
  Built b = BuildFor(Map(many), {}, 1.0);
  std::vector<std::pair<Vec2, Vec2>> queries;
  while (queries.size() < 40) {
    Vec2 s(ux(rng), uy(rng)), t(ux(rng), uy(rng));
    if (b.checker->PointFree(s) && b.checker->PointFree(t)) queries.push_back({s, t});
  }
  std::vector<Polyline> serial(queries.size());
  std::vector<PlanOutcome> serial_out(queries.size());
  for (size_t q = 0; q < queries.size(); ++q) {
    serial_out[q] = Query(b, queries[q].first, queries[q].second, &serial[q]);
  }
  std::vector<std::thread> threads;
  std::vector<int> mismatches(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 3; ++rep) {
        for (size_t q = 0; q < queries.size(); ++q) {
          Polyline path;
          PlanCounters ctr;
          PlanOutcome out = b.graph.ShortestPath(queries[q].first, queries[q].second, *b.checker,
                                                 {}, &path, &ctr);
          if (out != serial_out[q] || path != serial[q]) ++mismatches[t];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0);
}

// Every scenario of the paper worlds gets a valid skeleton path.
TEST(SkeletonGraphTest, PaperWorldsEveryScenarioHasAValidPath) {
  DPNAV_REQUIRE_SHARED(shared);
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(shared) / "worlds" / "paper";
  int worlds = 0, queries = 0;
  double ratio_sum = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    auto map = ReadMapFile(entry.path().string());
    ASSERT_TRUE(map.ok()) << map.status();
    fs::path scen_path = entry.path();
    scen_path.replace_extension(".scen");
    auto scen = ReadScenarioFile(scen_path.string());
    ASSERT_TRUE(scen.ok()) << scen.status();
    Built b = BuildFor(*map);
    CheckGraph(b);
    ++worlds;
    for (const ScenarioQuery& q : *scen) {
      auto [s, t] = QueryPoints(MapFormat::kRectWorldJson, q);
      Polyline path;
      ASSERT_EQ(Query(b, s, t, &path), PlanOutcome::kOk) << entry.path() << " query " << queries;
      CheckPath(b, s, t, path);
      const double len = PathLength(path);
      EXPECT_GE(len, q.optimal * (1 - 1e-6));
      ratio_sum += len / q.optimal;
      ++queries;
    }
  }
  EXPECT_EQ(worlds, 10);
  EXPECT_EQ(queries, 100);
  std::printf("paper worlds: %d queries, mean skeleton length / optimal = %.4f\n", queries,
              ratio_sum / std::max(queries, 1));
}

// MovingAI maps: the first scenarios of a few maps get valid paths no shorter
// than the Euclidean optimum.
TEST(SkeletonGraphTest, MovingAiScenariosHaveValidPaths) {
  DPNAV_REQUIRE_SHARED(shared);
  const std::string dir = shared + "/maps/movingai/";
  for (const std::string name : {"den520d", "maze-128-128-2", "room-64-64-8", "Berlin_1_256"}) {
    auto map = ReadMapFile(dir + name + ".map");
    ASSERT_TRUE(map.ok()) << map.status();
    auto opt = ReadOptimalCsv(dir + name + "-random-1.scen.optimal.csv");
    ASSERT_TRUE(opt.ok()) << opt.status();
    Built b = BuildFor(*map);
    CheckGraph(b);
    double ratio_sum = 0;
    int n = 0;
    for (size_t k = 0; k < opt->size() && k < 100; ++k) {
      const OptimalEntry& e = (*opt)[k];
      Polyline path;
      ASSERT_EQ(Query(b, e.start, e.goal, &path), PlanOutcome::kOk) << name << " query " << k;
      CheckPath(b, e.start, e.goal, path);
      const double len = PathLength(path);
      EXPECT_GE(len, e.optimal * (1 - 1e-6)) << name << " query " << k;
      ratio_sum += len / std::max(e.optimal, 1e-9);
      ++n;
    }
    std::printf("%s: %d queries, mean skeleton length / optimal = %.4f\n", name.c_str(), n,
                ratio_sum / std::max(n, 1));
  }
}

}  // namespace
}  // namespace dpnav
