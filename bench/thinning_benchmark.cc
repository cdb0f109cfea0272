// Map preparation benchmarks: rasterise + Zhang-Suen thinning + skeleton
// graph (the skeleton part of PreparedMap::Create), and thinning alone, on
// the paper worlds at 10 mm and 5 mm, an open 1024 x 1024 grid, a 1024 x 1024
// maze and MovingAI maps; plus skeleton (S-graph) query time on the paper
// worlds. Maps from ../shared are skipped when it is absent.
//
// Reference figures (../shared/README.md, skimage `skeletonize`, one thread):
// paper world 5 obstacles at 10 mm 774 ms, 230 obstacles 107 ms, 5 obstacles
// at 5 mm 6572 ms, open 1024^2 353 ms, maze 1024^2 26 ms.
//
// Run: build-*/bench/thinning_benchmark --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
// With DPNAV_DUMP_RASTERS=DIR every Thin/ raster is also written to
// DIR/<name>.pgm (255 = free, rows in memory order) for bench/prep_reference.py,
// which times skimage and OpenCV on the same rasters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/io/scenario.h"
#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/raster.h"
#include "core/planning/skeleton_graph.h"
#include "core/planning/thinning.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;

std::string SharedDir() {
  if (const char* env = std::getenv("DPNAV_SHARED_DIR"); env && *env) {
    return fs::is_directory(env) ? std::string(env) : std::string();
  }
  fs::path p = fs::path(DPNAV_SOURCE_DIR).parent_path() / "shared";
  return fs::is_directory(p / "maps") ? p.string() : std::string();
}

OccupancyGrid OpenGrid(int n) {
  OccupancyGrid g;
  g.name = "open-" + std::to_string(n);
  g.width = g.height = n;
  g.blocked.assign(static_cast<size_t>(n) * n, 0);
  return g;
}

// A perfect maze (depth-first, fixed seed) on `cells` x `cells` maze cells of
// `pitch` pixels: corridors pitch - 2 wide, walls 2 wide.
OccupancyGrid MazeGrid(int cells, int pitch) {
  OccupancyGrid g;
  const int n = cells * pitch;
  g.name = "maze-" + std::to_string(n);
  g.width = g.height = n;
  g.blocked.assign(static_cast<size_t>(n) * n, 1);
  auto carve = [&](int i0, int j0, int i1, int j1) {
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) g.blocked[static_cast<size_t>(j) * n + i] = 0;
  };
  std::vector<uint8_t> seen(static_cast<size_t>(cells) * cells, 0);
  std::mt19937 rng(1);
  std::vector<std::pair<int, int>> stack{{0, 0}};
  seen[0] = 1;
  const int w = pitch - 2;
  carve(1, 1, w, w);
  while (!stack.empty()) {
    auto [x, y] = stack.back();
    std::vector<std::pair<int, int>> next;
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx >= 0 && ny >= 0 && nx < cells && ny < cells && !seen[ny * cells + nx]) {
        next.push_back({nx, ny});
      }
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    auto [nx, ny] = next[rng() % next.size()];
    seen[ny * cells + nx] = 1;
    const int ax = std::min(x, nx) * pitch + 1, ay = std::min(y, ny) * pitch + 1;
    const int bx = std::max(x, nx) * pitch + w, by = std::max(y, ny) * pitch + w;
    carve(ax, ay, bx, by);
    stack.push_back({nx, ny});
  }
  return g;
}

struct Prepared {
  Map map;
  std::unique_ptr<CollisionChecker> checker;
  Raster raster;
  SkeletonGraph graph;
};

// Rasterise + thin + graph, timed as one preparation.
void BM_Prepare(benchmark::State& state, Map map, double resolution) {
  auto checker = MakeCollisionChecker(map);
  SkeletonGraph graph;
  for (auto _ : state) {
    auto raster = RasterizeMap(map, resolution);
    if (!raster.ok()) {
      state.SkipWithError(std::string(raster.status().message()).c_str());
      return;
    }
    auto g = SkeletonGraph::Build(*raster, *checker, {});
    if (!g.ok()) {
      state.SkipWithError(std::string(g.status().message()).c_str());
      return;
    }
    graph = std::move(g).value();
    benchmark::DoNotOptimize(graph);
  }
  const SkeletonBuildStats& st = graph.build_stats();
  state.counters["raster_w"] = st.raster_width;
  state.counters["raster_h"] = st.raster_height;
  state.counters["vertices"] = static_cast<double>(graph.num_vertices());
  state.counters["arcs"] = static_cast<double>(graph.num_arcs());
  state.counters["zs_iters"] = st.thinning_iterations;
  state.counters["thin_ms"] = st.thinning_ms;
  state.counters["graph_ms"] = st.graph_ms;
  state.counters["skel_px"] = static_cast<double>(st.skeleton_pixels);
  state.counters["bytes"] = static_cast<double>(graph.BytesHeld());
}

// Writes the raster as a binary PGM (255 = free) when DPNAV_DUMP_RASTERS is set.
void MaybeDump(const std::string& name, const Map& map, double resolution) {
  const char* dir = std::getenv("DPNAV_DUMP_RASTERS");
  if (dir == nullptr || *dir == 0) return;
  auto raster = RasterizeMap(map, resolution);
  if (!raster.ok()) return;
  std::string file = name;
  std::replace(file.begin(), file.end(), '/', '_');
  std::ofstream out(fs::path(dir) / (file + ".pgm"), std::ios::binary);
  out << "P5\n" << raster->width << " " << raster->height << "\n255\n";
  for (uint8_t v : raster->free) out.put(v ? static_cast<char>(255) : 0);
}

// Zhang-Suen alone on the map's raster (what skimage's figure measures).
void BM_Thin(benchmark::State& state, Map map, double resolution) {
  auto raster = RasterizeMap(map, resolution);
  if (!raster.ok()) {
    state.SkipWithError(std::string(raster.status().message()).c_str());
    return;
  }
  ThinningOptions opt;
  opt.diagonal_pinch_blocked = raster->diagonal_pinch_blocked;
  ThinningStats st;
  for (auto _ : state) {
    std::vector<uint8_t> img = raster->free;
    ThinZhangSuen(&img, raster->width, raster->height, opt, &st);
    benchmark::DoNotOptimize(img.data());
  }
  state.counters["zs_iters"] = st.iterations;
  state.counters["visited_per_px"] =
      static_cast<double>(st.pixels_visited) / (raster->width * raster->height);
}

// Skeleton (S-graph) queries of a paper world's scenario file, round robin.
void BM_SkeletonQuery(benchmark::State& state, Map map, std::vector<ScenarioQuery> queries) {
  auto checker = MakeCollisionChecker(map);
  auto raster = RasterizeMap(map, 0);
  auto graph = SkeletonGraph::Build(*raster, *checker, {});
  if (!graph.ok() || queries.empty()) {
    state.SkipWithError("no graph or no queries");
    return;
  }
  size_t k = 0;
  Polyline path;
  double ratio = 0;
  int n = 0;
  for (auto _ : state) {
    const ScenarioQuery& q = queries[k++ % queries.size()];
    PlanCounters ctr;
    graph->ShortestPath(q.start, q.goal, *checker, {}, &path, &ctr);
    benchmark::DoNotOptimize(path.data());
    if (n < static_cast<int>(queries.size())) {
      ratio += PathLength(path) / q.optimal;
      ++n;
    }
  }
  state.counters["len_ratio"] = n ? ratio / n : 0;
}

void RegisterAll() {
  auto reg = [](const std::string& name, auto fn, const Map& map, double res) {
    benchmark::RegisterBenchmark(name.c_str(), fn, map, res)->Unit(benchmark::kMillisecond);
    if (name.rfind("Thin/", 0) == 0) MaybeDump(name.substr(5), map, res);
  };
  reg("Prepare/open-1024", BM_Prepare, Map(OpenGrid(1024)), 0.0);
  reg("Thin/open-1024", BM_Thin, Map(OpenGrid(1024)), 0.0);
  reg("Prepare/maze-1024", BM_Prepare, Map(MazeGrid(128, 8)), 0.0);
  reg("Thin/maze-1024", BM_Thin, Map(MazeGrid(128, 8)), 0.0);
  const std::string shared = SharedDir();
  if (shared.empty()) {
    std::fprintf(stderr, "../shared is absent: paper worlds and MovingAI maps skipped\n");
    return;
  }
  std::vector<fs::path> worlds;
  for (const auto& e : fs::directory_iterator(fs::path(shared) / "worlds" / "paper")) {
    if (e.path().extension() == ".json") worlds.push_back(e.path());
  }
  std::sort(worlds.begin(), worlds.end());
  for (const fs::path& p : worlds) {
    auto map = ReadMapFile(p.string());
    if (!map.ok()) continue;
    const std::string stem = p.stem().string();
    reg("Prepare/" + stem + "/10mm", BM_Prepare, *map, 10.0);
    reg("Thin/" + stem + "/10mm", BM_Thin, *map, 10.0);
    reg("Prepare/" + stem + "/default", BM_Prepare, *map, 0.0);
    if (stem == "rect-005-s2026" || stem == "rect-230-s2026") {
      reg("Prepare/" + stem + "/5mm", BM_Prepare, *map, 5.0);
      reg("Thin/" + stem + "/5mm", BM_Thin, *map, 5.0);
    }
    fs::path scen = p;
    scen.replace_extension(".scen");
    auto queries = ReadScenarioFile(scen.string());
    if (queries.ok()) {
      benchmark::RegisterBenchmark(("SkeletonQuery/" + stem).c_str(), BM_SkeletonQuery, *map,
                                   *queries)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  for (const std::string name : {"den520d", "maze-128-128-2", "AR0011SR", "TheFrozenSea"}) {
    auto map = ReadMapFile(shared + "/maps/movingai/" + name + ".map");
    if (!map.ok()) continue;
    reg("Prepare/" + name, BM_Prepare, *map, 0.0);
    reg("Thin/" + name, BM_Thin, *map, 0.0);
  }
  for (const std::string name : {"warehouse", "aws_small_warehouse_002/map"}) {
    auto map = ReadMapFile(shared + "/maps/ros/" + name + ".yaml");
    if (!map.ok()) continue;
    const std::string stem = name == "warehouse" ? "ros-warehouse" : "ros-aws-warehouse";
    reg("Prepare/" + stem, BM_Prepare, *map, 0.0);
    reg("Thin/" + stem, BM_Thin, *map, 0.0);
  }
}

}  // namespace
}  // namespace dpnav

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  dpnav::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
