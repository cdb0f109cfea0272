#include "core/render/internal/render_cells.h"

#include <cstddef>

namespace dpnav::render_internal {

std::vector<CellRect> MergeCells(int width, int height, const std::vector<uint8_t>& cells) {
  std::vector<CellRect> done;
  if (width <= 0 || height <= 0 ||
      cells.size() < static_cast<size_t>(width) * static_cast<size_t>(height)) {
    return done;
  }
  std::vector<CellRect> open;  // Rectangles reaching the previous row, by i.
  std::vector<CellRect> next;
  for (int j = 0; j < height; ++j) {
    const uint8_t* row = cells.data() + static_cast<size_t>(j) * width;
    next.clear();
    size_t k = 0;  // Into `open`, whose runs are sorted and disjoint.
    int i = 0;
    while (i < width) {
      if (row[i] == 0) {
        ++i;
        continue;
      }
      const int a = i;
      while (i < width && row[i] != 0) ++i;
      const int w = i - a;
      // Rectangles that ended left of this run are finished.
      while (k < open.size() && open[k].i < a) done.push_back(open[k++]);
      if (k < open.size() && open[k].i == a && open[k].w == w) {
        CellRect r = open[k++];
        ++r.h;
        next.push_back(r);
      } else {
        next.push_back(CellRect{a, j, w, 1});
      }
    }
    while (k < open.size()) done.push_back(open[k++]);
    open.swap(next);
  }
  done.insert(done.end(), open.begin(), open.end());
  return done;
}

}  // namespace dpnav::render_internal
