#include "core/planning/internal/distance_transform.h"

#include <algorithm>
#include <limits>

namespace dpnav::planning_internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// 1-D squared distance transform of f (n samples) into d.
void Transform1D(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  int first = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] < kInf) {
      first = q;
      break;
    }
  }
  if (first < 0) {
    for (int q = 0; q < n; ++q) d[q] = kInf;
    return;
  }
  v[0] = first;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = first + 1; q < n; ++q) {
    if (f[q] == kInf) continue;
    double s;
    while (true) {
      const int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
      if (s <= z[k] && k > 0) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

std::vector<double> SquaredDistanceToBlocked(const std::vector<uint8_t>& blocked, int width,
                                             int height) {
  const size_t n = static_cast<size_t>(width) * height;
  std::vector<double> grid(n);
  for (size_t k = 0; k < n; ++k) grid[k] = blocked[k] ? 0.0 : kInf;
  const int m = std::max(width, height);
  std::vector<double> f(m), d(m), z(m + 1);
  std::vector<int> v(m);
  // Columns.
  for (int i = 0; i < width; ++i) {
    for (int j = 0; j < height; ++j) f[j] = grid[static_cast<size_t>(j) * width + i];
    Transform1D(f.data(), height, d.data(), v.data(), z.data());
    for (int j = 0; j < height; ++j) grid[static_cast<size_t>(j) * width + i] = d[j];
  }
  // Rows.
  for (int j = 0; j < height; ++j) {
    double* row = &grid[static_cast<size_t>(j) * width];
    for (int i = 0; i < width; ++i) f[i] = row[i];
    Transform1D(f.data(), width, d.data(), v.data(), z.data());
    for (int i = 0; i < width; ++i) row[i] = d[i];
  }
  return grid;
}

}  // namespace dpnav::planning_internal
