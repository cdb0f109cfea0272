// SkeletonGraph::Build: the thinned raster traced into vertices and arcs
// (internal/skeleton_trace.h), spurs pruned, arcs simplified, the spatial
// index and the bit rasters the queries use. The queries are in
// skeleton_graph.cc.
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/planning/internal/skeleton_shared.h"
#include "core/planning/internal/skeleton_trace.h"
#include "core/planning/skeleton_graph.h"
#include "core/planning/thinning.h"

namespace dpnav {
namespace {

using planning_internal::BuildArc;
using planning_internal::ForEachNonZero;
using planning_internal::kBlock;
using planning_internal::kIndexed;
using planning_internal::PackNonZero;
using planning_internal::PixelGraph;
using planning_internal::PixelSkeleton;
using planning_internal::SimplifyChain;

absl::Status StopStatus(const StopCondition& stop, absl::string_view what) {
  if (stop.Check() == StopReason::kCancelled) {
    return absl::CancelledError(absl::StrCat(what, " cancelled"));
  }
  return absl::DeadlineExceededError(absl::StrCat(what, ": deadline exceeded"));
}

absl::Status CheckBuildInput(const Raster& r, const SkeletonOptions& options) {
  if (r.width <= 0 || r.height <= 0 ||
      r.free.size() != static_cast<size_t>(r.width) * static_cast<size_t>(r.height)) {
    return absl::InvalidArgumentError(absl::StrCat("skeleton: raster of ", r.width, " x ", r.height,
                                                   " with ", r.free.size(),
                                                   " cells is inconsistent"));
  }
  if (static_cast<int64_t>(r.width) * r.height > kMaxGridCells) {
    return absl::ResourceExhaustedError("skeleton: raster too large");
  }
  if (!(r.resolution > 0) || !std::isfinite(r.resolution) || !IsFinite(r.origin)) {
    return absl::InvalidArgumentError("skeleton: raster resolution/origin must be finite, > 0");
  }
  if (!std::isfinite(options.min_spur_length) || !std::isfinite(options.simplify_tolerance)) {
    return absl::InvalidArgumentError("skeleton: options must be finite");
  }
  if (options.attach_candidates < 1 || options.attach_candidates > 64) {
    return absl::InvalidArgumentError("skeleton: attach_candidates must be in 1..64");
  }
  return absl::OkStatus();
}

// The thinned raster traced into a pixel graph, spurs pruned, with the
// numbering of its live vertices in the SkeletonGraph.
struct PrunedSkeleton {
  PixelSkeleton pixels;
  PixelGraph graph;
  std::vector<uint8_t> vertex_alive;
  std::vector<uint32_t> new_id;  // Pixel-graph vertex -> graph vertex (UINT32_MAX: pruned).
};

// Steps 1 and 2: thinning, then the vertices and arcs of the pixel
// skeleton, spurs pruned (the times and counts into *st).
absl::StatusOr<PrunedSkeleton> ThinAndTrace(const Raster& r, double min_spur,
                                            const StopCondition& stop, SkeletonBuildStats* st) {
  const absl::Time t0 = absl::Now();
  std::vector<uint8_t> px = r.free;
  ThinningOptions topt;
  topt.diagonal_pinch_blocked = r.diagonal_pinch_blocked;
  ThinningStats tstats;
  if (!ThinZhangSuen(&px, r.width, r.height, topt, &tstats, stop)) {
    return StopStatus(stop, "skeleton thinning");
  }
  st->thinning_iterations = tstats.iterations;
  st->thinning_ms = absl::ToDoubleMilliseconds(absl::Now() - t0);

  std::vector<uint32_t> skeleton;
  ForEachNonZero(px, [&](size_t c) { skeleton.push_back(static_cast<uint32_t>(c)); });
  st->skeleton_pixels = skeleton.size();
  PrunedSkeleton ps{PixelSkeleton(r, std::move(px)), {}, {}, {}};
  ps.graph = planning_internal::TraceSkeleton(ps.pixels, skeleton);
  if (stop.ShouldStop()) return StopStatus(stop, "skeleton graph");
  st->spurs_pruned = planning_internal::PruneSpurs(&ps.graph, min_spur, &ps.vertex_alive);
  return ps;
}

// The live vertices, numbered compactly (into ps->new_id).
std::vector<Vec2> NumberVertices(PrunedSkeleton* ps) {
  std::vector<Vec2> vertices;
  const PixelGraph& pg = ps->graph;
  ps->new_id.assign(pg.vertex_cell.size(), UINT32_MAX);
  for (uint32_t v = 0; v < pg.vertex_cell.size(); ++v) {
    if (!ps->vertex_alive[v]) continue;
    ps->new_id[v] = static_cast<uint32_t>(vertices.size());
    vertices.push_back(ps->pixels.Center(pg.vertex_cell[v]));
  }
  return vertices;
}

// The graph's per-arc tables Build fills: the arcs, their pixel chains and,
// per polyline point, its chain position and the length up to it (CSR).
struct ArcTables {
  std::vector<SkeletonGraph::Arc>* arcs;
  std::vector<uint32_t>* chain_start;
  std::vector<uint32_t>* chain_cells;
  std::vector<uint32_t>* poly_start;
  std::vector<uint32_t>* poly_pos;
  std::vector<double>* poly_cum;
};

// Each live arc simplified to a polyline free in the exact map, its pixel
// chain kept; marks *has_arc per vertex. Returns the collision checks made.
absl::StatusOr<uint64_t> AddArcs(const CollisionChecker& checker, const StopCondition& stop,
                                 double tolerance, PrunedSkeleton* ps, const ArcTables& t,
                                 std::vector<uint8_t>* has_arc, uint64_t* polyline_points) {
  const PixelSkeleton& sk = ps->pixels;
  t.chain_start->push_back(0);
  t.poly_start->push_back(0);
  std::vector<uint32_t> keep;
  uint64_t checks = 0;
  for (BuildArc& a : ps->graph.arcs) {
    if (!a.alive) continue;
    if ((t.arcs->size() & 63) == 63 && stop.ShouldStop()) {
      return StopStatus(stop, "skeleton graph");
    }
    SkeletonGraph::Arc arc;
    arc.from = ps->new_id[a.from];
    arc.to = ps->new_id[a.to];
    (*has_arc)[arc.from] = (*has_arc)[arc.to] = 1;
    const uint32_t n = static_cast<uint32_t>(a.chain.size());
    keep.assign(1, 0);
    SimplifyChain([&](uint32_t k) { return sk.Center(a.chain[k]); }, n, tolerance, checker, &keep,
                  &checks);
    double cum = 0;
    for (size_t k = 0; k < keep.size(); ++k) {
      const Vec2 p = sk.Center(a.chain[keep[k]]);
      if (k > 0) cum += (p - arc.polyline.back()).norm();
      arc.polyline.push_back(p);
      t.poly_pos->push_back(keep[k]);
      t.poly_cum->push_back(cum);
    }
    arc.length = cum;
    t.poly_start->push_back(static_cast<uint32_t>(t.poly_pos->size()));
    t.chain_cells->insert(t.chain_cells->end(), a.chain.begin(), a.chain.end());
    t.chain_start->push_back(static_cast<uint32_t>(t.chain_cells->size()));
    *polyline_points += arc.polyline.size();
    t.arcs->push_back(std::move(arc));
    a.chain = {};
  }
  return checks;
}

// Vertex -> incident arcs (CSR; a loop is listed once). `Entry` is the
// graph's adjacency entry {length, other end, arc}.
template <class Entry>
void BuildAdjacency(const std::vector<SkeletonGraph::Arc>& arcs, size_t num_vertices,
                    std::vector<uint32_t>* adj_start, std::vector<Entry>* adj) {
  adj_start->assign(num_vertices + 1, 0);
  for (const SkeletonGraph::Arc& a : arcs) {
    ++(*adj_start)[a.from + 1];
    if (a.to != a.from) ++(*adj_start)[a.to + 1];
  }
  for (size_t v = 0; v < num_vertices; ++v) (*adj_start)[v + 1] += (*adj_start)[v];
  adj->resize((*adj_start)[num_vertices]);
  std::vector<uint32_t> fill(adj_start->begin(), adj_start->end() - 1);
  for (uint32_t a = 0; a < arcs.size(); ++a) {
    const SkeletonGraph::Arc& arc = arcs[a];
    (*adj)[fill[arc.from]++] = Entry{arc.length, arc.to, a};
    if (arc.to != arc.from) (*adj)[fill[arc.to]++] = Entry{arc.length, arc.from, a};
  }
}

// (block, entry) pairs grouped by block, in order (CSR).
template <class Entry>
void GroupByBlock(const std::vector<std::pair<uint32_t, Entry>>& items, size_t num_blocks,
                  std::vector<uint32_t>* block_start, std::vector<Entry>* entries) {
  block_start->assign(num_blocks + 1, 0);
  for (const auto& it : items) ++(*block_start)[it.first + 1];
  for (size_t b = 0; b < num_blocks; ++b) (*block_start)[b + 1] += (*block_start)[b];
  entries->resize(items.size());
  std::vector<uint32_t> fill(block_start->begin(), block_start->end() - 1);
  for (const auto& it : items) (*entries)[fill[it.first]++] = it.second;
}

// One bit per raster cell: the cells of the entries (which have i, j).
template <class Entry>
std::vector<uint64_t> CellBits(const std::vector<Entry>& entries, const Raster& r) {
  std::vector<uint64_t> bits((r.free.size() + 63) / 64, 0);
  for (const Entry& e : entries) {
    const size_t c = static_cast<size_t>(e.j) * r.width + e.i;
    bits[c >> 6] |= uint64_t{1} << (c & 63);
  }
  return bits;
}

}  // namespace

absl::StatusOr<SkeletonGraph> SkeletonGraph::Build(const Raster& free_raster,
                                                   const CollisionChecker& checker,
                                                   const SkeletonOptions& options,
                                                   const StopCondition& stop) {
  const Raster& r = free_raster;
  if (absl::Status input = CheckBuildInput(r, options); !input.ok()) return input;
  SkeletonGraph sg;
  sg.raster_width_ = r.width;
  sg.raster_height_ = r.height;
  sg.resolution_ = r.resolution;
  sg.origin_ = r.origin;
  sg.simplify_tolerance_ =
      options.simplify_tolerance < 0 ? r.resolution : options.simplify_tolerance;
  sg.attach_candidates_ = options.attach_candidates;
  const double min_spur = options.min_spur_length < 0 ? 3 * r.resolution : options.min_spur_length;
  SkeletonBuildStats& st = sg.stats_;
  st.raster_width = r.width;
  st.raster_height = r.height;

  // 1. Thinning; 2. vertices and arcs of the pixel skeleton, spurs pruned.
  const absl::Time t0 = absl::Now();
  absl::StatusOr<PrunedSkeleton> pruned = ThinAndTrace(r, min_spur, stop, &st);
  if (!pruned.ok()) return pruned.status();
  PixelSkeleton& sk = pruned->pixels;
  const PixelGraph& pg = pruned->graph;

  // 3. Compact numbering, polylines, adjacency.
  sg.vertices_ = NumberVertices(&*pruned);
  std::vector<uint8_t> has_arc(sg.vertices_.size(), 0);
  const ArcTables tables{&sg.arcs_,       &sg.chain_start_, &sg.chain_cells_,
                         &sg.poly_start_, &sg.poly_pos_,    &sg.poly_cum_};
  absl::StatusOr<uint64_t> checks = AddArcs(checker, stop, sg.simplify_tolerance_, &*pruned, tables,
                                            &has_arc, &st.polyline_points);
  if (!checks.ok()) return checks.status();
  st.collision_checks = *checks;
  BuildAdjacency(sg.arcs_, sg.vertices_.size(), &sg.adj_start_, &sg.adj_);

  // 4. Spatial index: each kept skeleton pixel once, bucketed by block.
  sg.blocks_x_ = (r.width + kBlock - 1) / kBlock;
  sg.blocks_y_ = (r.height + kBlock - 1) / kBlock;
  std::vector<std::pair<uint32_t, IndexEntry>> items;  // (block, entry).
  const uint32_t W = static_cast<uint32_t>(r.width);
  auto block_of = [&](uint32_t cell) {
    const uint32_t i = cell % W, j = cell / W;
    return (j / kBlock) * static_cast<uint32_t>(sg.blocks_x_) + i / kBlock;
  };
  for (uint32_t a = 0; a < sg.arcs_.size(); ++a) {
    for (uint32_t k = sg.chain_start_[a]; k < sg.chain_start_[a + 1]; ++k) {
      const uint32_t c = sg.chain_cells_[k];
      if (sk[c] & kIndexed) continue;
      sk[c] |= kIndexed;
      items.push_back({block_of(c), IndexEntry{a, k - sg.chain_start_[a], c % W, c / W}});
    }
  }
  for (uint32_t v = 0; v < pg.vertex_cell.size(); ++v) {
    const uint32_t id = pruned->new_id[v];
    if (!pruned->vertex_alive[v] || has_arc[id]) continue;
    const uint32_t c = pg.vertex_cell[v];
    sk[c] |= kIndexed;
    items.push_back({block_of(c), IndexEntry{kLoneVertex | id, 0, c % W, c / W}});
  }
  GroupByBlock(items, static_cast<size_t>(sg.blocks_x_) * sg.blocks_y_, &sg.block_start_,
               &sg.entries_);
  sg.free_bits_ = PackNonZero(r.free);
  sg.skeleton_bits_ = CellBits(sg.entries_, r);
  sg.diagonal_pinch_blocked_ = r.diagonal_pinch_blocked;
  st.graph_ms = absl::ToDoubleMilliseconds(absl::Now() - t0) - st.thinning_ms;
  return sg;
}

size_t SkeletonGraph::BytesHeld() const {
  size_t bytes = sizeof(*this) + vertices_.capacity() * sizeof(Vec2) +
                 arcs_.capacity() * sizeof(Arc) + adj_start_.capacity() * 4 +
                 adj_.capacity() * sizeof(AdjEntry) + chain_start_.capacity() * 4 +
                 chain_cells_.capacity() * 4 + poly_start_.capacity() * 4 +
                 poly_pos_.capacity() * 4 + poly_cum_.capacity() * sizeof(double) +
                 block_start_.capacity() * 4 + entries_.capacity() * sizeof(IndexEntry) +
                 (free_bits_.capacity() + skeleton_bits_.capacity()) * sizeof(uint64_t);
  for (const Arc& a : arcs_) bytes += a.polyline.capacity() * sizeof(Vec2);
  return bytes;
}

}  // namespace dpnav
