// Direct tests of the exact Euclidean distance transform
// (core/planning/internal/distance_transform) against a brute-force O(n^2)
// transform (every cell against every blocked cell) on random grids of every
// shape and density, and on the edge cases: nothing blocked (+inf
// everywhere), everything blocked (0), one row, one column, one cell.
#include "core/planning/internal/distance_transform.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace dpnav {
namespace {

using planning_internal::SquaredDistanceToBlocked;

// Squared distance in cells from each cell centre to the nearest blocked
// cell's centre, by trying every pair; +inf when nothing is blocked.
std::vector<double> BruteForce(const std::vector<uint8_t>& blocked, int width, int height) {
  std::vector<double> out(blocked.size(), std::numeric_limits<double>::infinity());
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      double& best = out[static_cast<size_t>(j) * width + i];
      for (int q = 0; q < height; ++q) {
        for (int p = 0; p < width; ++p) {
          if (!blocked[static_cast<size_t>(q) * width + p]) continue;
          const double d = static_cast<double>((p - i) * (p - i) + (q - j) * (q - j));
          if (d < best) best = d;
        }
      }
    }
  }
  return out;
}

void ExpectMatches(const std::vector<uint8_t>& blocked, int width, int height) {
  const std::vector<double> got = SquaredDistanceToBlocked(blocked, width, height);
  const std::vector<double> want = BruteForce(blocked, width, height);
  ASSERT_EQ(got.size(), want.size());
  // Squared distances between cell centres are integers: exact.
  for (size_t k = 0; k < got.size(); ++k) {
    ASSERT_EQ(got[k], want[k]) << "cell (" << k % width << ", " << k / width << ") of " << width
                               << " x " << height;
  }
}

TEST(DistanceTransformTest, RandomGridsMatchBruteForce) {
  std::mt19937_64 rng(20261216);
  std::uniform_int_distribution<int> size(1, 40);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const int width = size(rng), height = size(rng);
    // Densities from almost empty (a few isolated cells: long distances)
    // to almost full.
    const double density = trial % 5 == 0 ? 0.01 : unit(rng);
    std::vector<uint8_t> blocked(static_cast<size_t>(width) * height);
    // Any non-zero value counts as blocked.
    for (uint8_t& c : blocked) c = unit(rng) < density ? static_cast<uint8_t>(1 + trial % 255) : 0;
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    ExpectMatches(blocked, width, height);
  }
}

TEST(DistanceTransformTest, NothingBlockedIsInfinite) {
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{7, 3}, std::pair{1, 9}}) {
    const auto d =
        SquaredDistanceToBlocked(std::vector<uint8_t>(static_cast<size_t>(w) * h, 0), w, h);
    ASSERT_EQ(d.size(), static_cast<size_t>(w) * h);
    for (double v : d) EXPECT_TRUE(std::isinf(v) && v > 0) << v;
  }
}

TEST(DistanceTransformTest, EverythingBlockedIsZero) {
  const auto d = SquaredDistanceToBlocked(std::vector<uint8_t>(12, 1), 4, 3);
  for (double v : d) EXPECT_EQ(v, 0);
}

TEST(DistanceTransformTest, OneRowOneColumnOneCell) {
  ExpectMatches({0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1}, 11, 1);
  ExpectMatches({1, 0, 0, 0, 0, 0, 0, 0}, 1, 8);
  ExpectMatches({1}, 1, 1);
  ExpectMatches({0}, 1, 1);
  // A single blocked corner: the far corner of a 30 x 20 grid is at
  // 29^2 + 19^2 (closed form).
  std::vector<uint8_t> corner(30 * 20, 0);
  corner[0] = 1;
  const auto d = SquaredDistanceToBlocked(corner, 30, 20);
  EXPECT_EQ(d.back(), 29.0 * 29 + 19 * 19);
  ExpectMatches(corner, 30, 20);
}

}  // namespace
}  // namespace dpnav
