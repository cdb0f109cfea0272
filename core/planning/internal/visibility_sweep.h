// The grid visibility graph's diagonal candidates by a row sweep from each
// corner instead of one line test per pair. From corner a the sweep climbs
// the rows above a and keeps the set V of directions (slopes t = dx / dy,
// exact fractions) of one quadrant that no blocked cell interior below the
// current row cuts: each maximal run of blocked cells in a row band shadows
// the open interval of directions through its open box, and the band's
// runs are subtracted from V. A node b in row y with its direction in V
// crosses no blocked cell interior on the way from a (every cell the segment
// meets lies in a band below y, and only runs near V are skipped, whose
// shadows miss V); it may still pass through a pinch vertex, which the caller
// tests (PaddedGrid::OpenSegmentFree). The sweep ends when V is empty.
// tests/core/planning/visibility_sweep_test.cc checks the graph it gives
// against all-pairs line tests on random grids.
//
// An UpwardSweep is per-thread scratch over an immutable grid: not thread-safe.
#ifndef DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_SWEEP_H_
#define DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_SWEEP_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "core/planning/internal/visibility_grid.h"

namespace dpnav::planning_internal {

class UpwardSweep {
 public:
  // Lattice nodes (x, y) in row-major order; rows of one family of them
  // given by `ids` (node ids, ascending x within a row) and `row_offsets`
  // (ids of row y: [row_offsets[y], row_offsets[y + 1])).
  UpwardSweep(const PaddedGrid& grid, const std::vector<std::pair<int, int>>& lattice);

  // Calls visit(b) (an absl::Status) for every node b of the family, in
  // rows above (xa, ya), left of it (`right` false: dx < 0 < dy) or right of
  // it (dx > 0, dy > 0), whose segment from a crosses no blocked cell's
  // interior: row by row upwards, ascending x within a row. Stops at the
  // first error visit returns.
  template <typename Visit>
  absl::Status ForUnshaded(int xa, int ya, bool right, const std::vector<uint32_t>& ids,
                           const std::vector<uint32_t>& row_offsets, Visit&& visit);

 private:
  // An exact slope dx / dy, den > 0.
  struct Frac {
    int64_t num;
    int64_t den;
  };
  struct Interval {  // Closed.
    Frac lo;
    Frac hi;
  };
  static bool Less(const Frac& a, const Frac& b) { return a.num * b.den < b.num * a.den; }
  static bool LessEq(const Frac& a, const Frac& b) { return a.num * b.den <= b.num * a.den; }

  // Subtracts the shadows of band cy's runs from v_.
  void Shade(int cy);
  // The open interval of directions from a through the open box of run
  // [x0, x1) x (cy, cy + 1), cy >= ya_.
  Interval Shadow(int x0, int x1, int cy) const;
  // The first id in [first, last) whose node lies at or right of slope lo at dy.
  const uint32_t* FirstAtOrAfter(const uint32_t* first, const uint32_t* last, const Frac& lo,
                                 int64_t dy) const;

  int width_ = 0;
  int height_ = 0;
  const std::vector<std::pair<int, int>>& lattice_;
  // Per band cy (between vertex rows cy and cy + 1): its maximal runs of
  // blocked cells [x0, x1), ascending; band cy's are [band_start_[cy], [cy + 1]).
  std::vector<uint32_t> band_start_;
  std::vector<std::pair<int, int>> runs_;
  int xa_ = 0;
  int ya_ = 0;
  std::vector<Interval> v_, next_;
};

template <typename Visit>
absl::Status UpwardSweep::ForUnshaded(int xa, int ya, bool right, const std::vector<uint32_t>& ids,
                                      const std::vector<uint32_t>& row_offsets, Visit&& visit) {
  xa_ = xa;
  ya_ = ya;
  // Slopes beyond +-(width + 1) reach no vertex of a row above; they stand
  // for the horizontal directions.
  const Frac inf{width_ + 1, 1}, zero{0, 1}, minus_inf{-(width_ + 1), 1};
  v_.clear();
  v_.push_back(right ? Interval{zero, inf} : Interval{minus_inf, zero});
  for (int y = ya + 1; y <= height_ && !v_.empty(); ++y) {
    Shade(y - 1);
    const int64_t dy = y - ya;
    const uint32_t* row_first = ids.data() + row_offsets[y];
    const uint32_t* row_last = ids.data() + row_offsets[y + 1];
    if (row_first == row_last) continue;  // No node of the family in this row.
    const uint32_t* it = row_first;
    for (const Interval& iv : v_) {
      it = FirstAtOrAfter(it, row_last, iv.lo, dy);
      for (; it != row_last; ++it) {
        const int64_t dx = lattice_[*it].first - xa;
        // dx / dy <= hi.
        if (dx * iv.hi.den > iv.hi.num * dy) break;
        if (dx == 0) continue;  // The column: not a diagonal pair.
        if (absl::Status s = visit(*it); !s.ok()) return s;
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace dpnav::planning_internal

#endif  // DPNAV_CORE_PLANNING_INTERNAL_VISIBILITY_SWEEP_H_
