#include "core/planning/internal/visibility_sweep.h"

#include <algorithm>
#include <cmath>

namespace dpnav::planning_internal {

UpwardSweep::UpwardSweep(const PaddedGrid& grid, const std::vector<std::pair<int, int>>& lattice)
    : width_(grid.width()), height_(grid.height()), lattice_(lattice) {
  band_start_.assign(static_cast<size_t>(height_) + 1, 0);
  for (int cy = 0; cy < height_; ++cy) {
    band_start_[cy] = static_cast<uint32_t>(runs_.size());
    for (int x = 0; x < width_;) {
      if (!grid.Blocked(x, cy)) {
        ++x;
        continue;
      }
      const int x0 = x;
      while (x < width_ && grid.Blocked(x, cy)) ++x;
      runs_.emplace_back(x0, x);
    }
  }
  band_start_[height_] = static_cast<uint32_t>(runs_.size());
}

// Over the open box the slope dx / dy is continuous (dy > 0 there), so its
// directions are the open interval between the least and the greatest slope
// of the box's corners; a corner level with a (dy = 0) stands for a
// horizontal direction, and a corner on a itself for none.
UpwardSweep::Interval UpwardSweep::Shadow(int x0, int x1, int cy) const {
  const Frac inf{width_ + 1, 1}, minus_inf{-(width_ + 1), 1};
  Interval out{inf, minus_inf};
  for (const int x : {x0, x1}) {
    for (const int y : {cy, cy + 1}) {
      const int64_t dx = x - xa_, dy = y - ya_;
      Frac t{dx, dy};
      if (dy == 0) {
        if (dx == 0) continue;
        t = dx < 0 ? minus_inf : inf;
      }
      if (Less(t, out.lo)) out.lo = t;
      if (Less(out.hi, t)) out.hi = t;
    }
  }
  return out;
}

// Each interval of V, cut by the shadows of the runs that can meet it. In a
// band the runs' shadows begin in the runs' order (the least slope of a run
// grows with its left end), so one pass over them in x order suffices.
void UpwardSweep::Shade(int cy) {
  const std::pair<int, int>* r = runs_.data() + band_start_[cy];
  const std::pair<int, int>* last = runs_.data() + band_start_[cy + 1];
  if (r == last) return;
  const double bottom = cy - ya_, top = bottom + 1;
  // The x-range of the band inside the closed cone of slopes [lo, hi],
  // widened by a cell or two against rounding: no run outside it shadows
  // a direction of [lo, hi].
  auto x_range = [&](const Frac& flo, const Frac& fhi) {
    const double lo = static_cast<double>(flo.num) / static_cast<double>(flo.den);
    const double hi = static_cast<double>(fhi.num) / static_cast<double>(fhi.den);
    return std::make_pair(static_cast<int>(xa_ + std::min(lo * bottom, lo * top)) - 2,
                          static_cast<int>(xa_ + std::max(hi * bottom, hi * top)) + 2);
  };
  auto ends_by = [](int x) {
    return [x](const std::pair<int, int>& run) { return run.second <= x; };
  };
  // No run meets the whole of V's range: nothing changes.
  const auto [all_lo, all_hi] = x_range(v_.front().lo, v_.back().hi);
  r = std::partition_point(r, last, ends_by(all_lo));
  if (r == last || r->first >= all_hi) return;
  next_.clear();
  for (const Interval& iv : v_) {
    const auto [xl, xh] = x_range(iv.lo, iv.hi);
    r = std::partition_point(r, last, ends_by(xl));
    Frac cur = iv.lo;
    bool alive = true;
    for (const std::pair<int, int>* q = r; q != last && q->first < xh; ++q) {
      const Interval sh = Shadow(q->first, q->second, cy);
      if (!Less(sh.lo, iv.hi)) break;
      if (!Less(cur, sh.hi)) continue;
      if (LessEq(cur, sh.lo)) next_.push_back({cur, sh.lo});
      cur = sh.hi;
      if (Less(iv.hi, cur)) {
        alive = false;
        break;
      }
    }
    if (alive) next_.push_back({cur, iv.hi});
  }
  v_.swap(next_);
}

const uint32_t* UpwardSweep::FirstAtOrAfter(const uint32_t* first, const uint32_t* last,
                                            const Frac& lo, int64_t dy) const {
  return std::partition_point(first, last, [&](uint32_t v) {
    const int64_t dx = lattice_[v].first - xa_;
    return dx * lo.den < lo.num * dy;
  });
}

}  // namespace dpnav::planning_internal
