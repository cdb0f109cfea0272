// Memory benchmark: bytes held per prepared map and per raster cell, by
// the project's own accounting (PrepareStats::bytes_held, which the server's
// --cache-bytes budget counts, and VisibilityGraph::BytesHeld for the lazy
// visibility graph) cross-checked against what the heap really holds.
//
// Per map, one Memory/<kind>/<name> benchmark with one iteration (the time is
// that of PreparedMap::Create; the figures are counters):
//   cells          raster cells (grids: width x height)
//   bytes_held     PrepareStats::bytes_held (without the visibility graph)
//   heap_delta     glibc mallinfo2() bytes in use (uordblks + hblkhd) after
//                  Create minus before, with the input map already loaded
//   rss_delta      /proc/self/statm resident bytes after minus before
//                  (malloc_trim(0) before each reading; coarse: pages)
//   vis_bytes      VisibilityGraph::BytesHeld after the lazy build
//   vis_heap_delta heap bytes the lazy build left allocated
//   bytes_per_cell bytes_held / cells; heap_per_cell heap_delta / cells
// Maps: the ten paper worlds at the default raster, every MovingAI map and
// the ROS maps in ../shared (or $DPNAV_SHARED_DIR); skipped when absent.
// Single-threaded, so every allocation is in glibc's main arena.
//
//   build-bench/bench/memory_benchmark --benchmark_out=memory.json
//       --benchmark_out_format=json
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/planning/map.h"
#include "core/planning/prepared_map.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;

std::string SharedDir() {
  if (const char* env = std::getenv("DPNAV_SHARED_DIR"); env && *env) {
    return fs::is_directory(env) ? std::string(env) : std::string();
  }
  const fs::path p = fs::path(DPNAV_SOURCE_DIR).parent_path() / "shared";
  return fs::is_directory(p / "maps") ? p.string() : std::string();
}

double HeapInUse() {
  malloc_trim(0);
  const struct mallinfo2 mi = mallinfo2();
  return static_cast<double>(mi.uordblks) + static_cast<double>(mi.hblkhd);
}

double ResidentBytes() {
  long pages = 0, resident = 0;
  if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE));
}

void BM_Memory(benchmark::State& state, const std::string& path) {
  auto map = ReadMapFile(path);
  if (!map.ok()) {
    state.SkipWithError(std::string(map.status().message()).c_str());
    return;
  }
  double heap0 = 0, rss0 = 0, heap1 = 0, rss1 = 0, heap2 = 0;
  size_t bytes_held = 0, vis_bytes = 0, vis_nodes = 0, cells = 0;
  for (auto _ : state) {
    state.PauseTiming();
    heap0 = HeapInUse();
    rss0 = ResidentBytes();
    state.ResumeTiming();
    auto prepared = PreparedMap::Create(*map, PrepareOptions{});
    state.PauseTiming();
    if (!prepared.ok()) {
      state.SkipWithError(std::string(prepared.status().message()).c_str());
      return;
    }
    heap1 = HeapInUse();
    rss1 = ResidentBytes();
    const PrepareStats& s = (*prepared)->stats();
    bytes_held = s.bytes_held;
    cells = static_cast<size_t>(s.raster_width) * s.raster_height;
    auto built = (*prepared)->visibility();
    if (!built.ok()) {
      state.SkipWithError(std::string(built.status().message()).c_str());
      return;
    }
    const VisibilityGraph& vis = **built;
    heap2 = HeapInUse();
    vis_bytes = vis.BytesHeld();
    vis_nodes = vis.num_nodes();
    prepared->reset();
    state.ResumeTiming();
  }
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["bytes_held"] = static_cast<double>(bytes_held);
  state.counters["heap_delta"] = heap1 - heap0;
  state.counters["rss_delta"] = rss1 - rss0;
  state.counters["vis_bytes"] = static_cast<double>(vis_bytes);
  state.counters["vis_heap_delta"] = heap2 - heap1;
  state.counters["vis_nodes"] = static_cast<double>(vis_nodes);
  state.counters["bytes_per_cell"] = cells ? static_cast<double>(bytes_held) / cells : 0;
  state.counters["heap_per_cell"] = cells ? (heap1 - heap0) / cells : 0;
}

void RegisterAll() {
  const std::string shared = SharedDir();
  if (shared.empty()) {
    std::fprintf(stderr, "memory_benchmark: ../shared is absent: nothing to measure\n");
    return;
  }
  auto files = [](const fs::path& dir, const std::string& ext) {
    std::vector<std::string> out;
    if (!fs::is_directory(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  auto reg = [](const std::string& kind, const std::string& path) {
    std::string name = fs::path(path).stem().string();
    if (name == "map") name = fs::path(path).parent_path().filename().string();
    benchmark::RegisterBenchmark(("Memory/" + kind + "/" + name).c_str(), BM_Memory, path)
        ->Iterations(1)
        ->Repetitions(1)
        ->Unit(benchmark::kMillisecond);
  };
  for (const auto& p : files(fs::path(shared) / "worlds" / "paper", ".json")) reg("paper", p);
  for (const auto& p : files(fs::path(shared) / "maps" / "movingai", ".map")) reg("movingai", p);
  for (const auto& p : files(fs::path(shared) / "maps" / "ros", ".yaml")) reg("ros", p);
}

}  // namespace
}  // namespace dpnav

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  dpnav::RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
