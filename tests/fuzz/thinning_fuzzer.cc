// Fuzz target: bytes -> a small binary raster -> ThinZhangSuen -> skeleton
// graph (SkeletonGraph::Build) -> one skeleton query.
//
// Input layout: byte 0 width - 1 (mod 48), byte 1 height - 1 (mod 48),
// byte 2 flags (bit 0 diagonal_pinch_blocked, bit 1 clean-up off, bits 2-3
// min_spur_length), bytes 3..6 the query's start and goal cells, then the
// raster, one bit per cell (missing bits are 0 = blocked).
//
// Thinning invariants: the skeleton is 0/1 and inside the input; without the
// pinch rule, the number of 8-components of the foreground and of
// 4-components of the background (holes; outside counts as background) are
// unchanged; with it, the number of foreground components under the
// pinch-aware adjacency of the input is unchanged; thinning a clean skeleton
// again (no pinch rule) changes nothing.
// Graph invariants: arcs join existing vertices, each polyline runs from its
// vertex to its vertex and is free in the exact map; a query between free
// cells returns a free path from start to goal, and NO_PATH only when the
// exact map does not connect them.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "core/planning/raster.h"
#include "core/planning/skeleton_graph.h"
#include "core/planning/thinning.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

constexpr int kMaxSide = 48;

// Components of the pixels with value `fg` in a (w + 2) x (h + 2) padded
// image. `eight`: 8-adjacency, with a diagonal step refused when
// `pinch_source` (padded, same layout) has both orthogonal pixels beside it
// at 0 (the pinch rule); otherwise 4-adjacency.
int CountComponents(const std::vector<uint8_t>& padded, int pw, int ph, uint8_t fg, bool eight,
                    const std::vector<uint8_t>* pinch_source) {
  std::vector<uint8_t> seen(padded.size(), 0);
  std::vector<int> stack;
  int count = 0;
  for (int start = 0; start < pw * ph; ++start) {
    if (padded[start] != fg || seen[start]) continue;
    ++count;
    seen[start] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int x = c % pw, y = c / pw;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const bool diagonal = dx != 0 && dy != 0;
          if (diagonal && !eight) continue;
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= pw || ny >= ph) continue;
          const int n = ny * pw + nx;
          if (padded[n] != fg || seen[n]) continue;
          if (diagonal && pinch_source != nullptr && (*pinch_source)[y * pw + nx] == 0 &&
              (*pinch_source)[ny * pw + x] == 0) {
            continue;
          }
          seen[n] = 1;
          stack.push_back(n);
        }
      }
    }
  }
  return count;
}

// Whether padded cells a and b are joined by free cells under the exact
// grid map's adjacency (8-adjacency, no pinched corners).
bool SameComponent(const std::vector<uint8_t>& padded, int pw, int ph, int a, int b) {
  std::vector<uint8_t> seen(padded.size(), 0);
  std::vector<int> stack{a};
  seen[a] = 1;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    if (c == b) return true;
    const int x = c % pw, y = c / pw;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= pw || ny >= ph) continue;
        const int n = ny * pw + nx;
        if (!padded[n] || seen[n]) continue;
        if (dx != 0 && dy != 0 && !padded[y * pw + nx] && !padded[ny * pw + x]) continue;
        seen[n] = 1;
        stack.push_back(n);
      }
    }
  }
  return false;
}

std::vector<uint8_t> Pad(const std::vector<uint8_t>& img, int w, int h) {
  std::vector<uint8_t> out(static_cast<size_t>(w + 2) * (h + 2), 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) out[(j + 1) * (w + 2) + i + 1] = img[j * w + i] ? 1 : 0;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 7) return 0;
  const int w = data[0] % kMaxSide + 1;
  const int h = data[1] % kMaxSide + 1;
  const bool pinch = (data[2] & 1) != 0;
  const bool cleanup = (data[2] & 2) == 0;
  const double spur = (data[2] >> 2) & 3;  // 0..3 cells.
  const int si = data[3] % w, sj = data[4] % h, gi = data[5] % w, gj = data[6] % h;
  std::vector<uint8_t> input(static_cast<size_t>(w) * h, 0);
  for (size_t k = 0; k < input.size(); ++k) {
    const size_t byte = 7 + k / 8;
    if (byte < size) input[k] = (data[byte] >> (k % 8)) & 1;
  }

  // Thinning.
  std::vector<uint8_t> skel = input;
  dpnav::ThinningOptions topts;
  topts.diagonal_pinch_blocked = pinch;
  topts.cleanup = cleanup;
  dpnav::ThinningStats stats;
  FUZZ_CHECK(dpnav::ThinZhangSuen(&skel, w, h, topts, &stats));
  for (size_t k = 0; k < skel.size(); ++k) {
    FUZZ_CHECK(skel[k] == 0 || skel[k] == 1);
    FUZZ_CHECK(skel[k] == 0 || input[k] != 0);
  }
  const int pw = w + 2, ph = h + 2;
  const std::vector<uint8_t> pin = Pad(input, w, h), psk = Pad(skel, w, h);
  if (!pinch) {
    FUZZ_CHECK(CountComponents(pin, pw, ph, 1, true, nullptr) ==
               CountComponents(psk, pw, ph, 1, true, nullptr));
    FUZZ_CHECK(CountComponents(pin, pw, ph, 0, false, nullptr) ==
               CountComponents(psk, pw, ph, 0, false, nullptr));
    if (cleanup) {
      std::vector<uint8_t> again = skel;
      FUZZ_CHECK(dpnav::ThinZhangSuen(&again, w, h, topts));
      FUZZ_CHECK(again == skel);
    }
  } else {
    FUZZ_CHECK(CountComponents(pin, pw, ph, 1, true, &pin) ==
               CountComponents(psk, pw, ph, 1, true, &pin));
  }

  // The skeleton graph of the same raster as a grid map (resolution 1).
  dpnav::OccupancyGrid grid;
  grid.name = "fuzz";
  grid.width = w;
  grid.height = h;
  grid.blocked.resize(input.size());
  for (size_t k = 0; k < input.size(); ++k) grid.blocked[k] = input[k] ? 0 : 1;
  const dpnav::GridCollisionChecker checker(grid);
  auto raster = dpnav::RasterizeMap(dpnav::Map(grid), 0);
  FUZZ_CHECK(raster.ok());
  FUZZ_CHECK(raster->free == input && raster->diagonal_pinch_blocked);
  dpnav::SkeletonOptions sopts;
  sopts.min_spur_length = spur;
  auto graph = dpnav::SkeletonGraph::Build(*raster, checker, sopts);
  FUZZ_CHECK(graph.ok());
  const size_t nv = graph->num_vertices();
  for (const auto& arc : graph->arcs()) {
    FUZZ_CHECK(arc.from < nv && arc.to < nv);
    FUZZ_CHECK(arc.polyline.size() >= 2);
    FUZZ_CHECK(arc.polyline.front() == graph->vertices()[arc.from]);
    FUZZ_CHECK(arc.polyline.back() == graph->vertices()[arc.to]);
    FUZZ_CHECK(checker.PathFree(arc.polyline));
  }

  // One query between two free cells.
  if (input[sj * w + si] && input[gj * w + gi]) {
    const dpnav::Vec2 start(si + 0.5, sj + 0.5), goal(gi + 0.5, gj + 0.5);
    dpnav::Polyline path;
    dpnav::PlanCounters counters;
    const dpnav::PlanOutcome outcome =
        graph->ShortestPath(start, goal, checker, dpnav::StopCondition(), &path, &counters);
    FUZZ_CHECK(outcome == dpnav::PlanOutcome::kOk || outcome == dpnav::PlanOutcome::kNoPath);
    // Complete: cells joined in the exact map (8-adjacency without pinched
    // corners) are always answered.
    if (SameComponent(pin, pw, ph, (sj + 1) * pw + si + 1, (gj + 1) * pw + gi + 1)) {
      FUZZ_CHECK(outcome == dpnav::PlanOutcome::kOk);
    }
    if (outcome == dpnav::PlanOutcome::kOk) {
      FUZZ_CHECK(path.size() >= 2);
      FUZZ_CHECK(path.front() == start && path.back() == goal);
      FUZZ_CHECK(checker.PathFree(path));
    }
  }
  return 0;
}
