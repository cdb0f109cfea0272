// The load tester's log-linear histogram: bucket arithmetic and the bound on
// the relative error of quantiles, against exact quantiles of random data.
#include "client/loadtest/histogram.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace dpnav::loadtest {
namespace {

TEST(HistogramTest, BucketsTileTheRangeWithoutGaps) {
  // Consecutive buckets touch, and every value lands in the bucket whose
  // range holds it.
  for (size_t i = 0; i + 1 < Histogram::BucketIndex(~uint64_t{0}); ++i) {
    ASSERT_EQ(Histogram::BucketLow(i) + Histogram::BucketWidth(i), Histogram::BucketLow(i + 1))
        << i;
  }
  std::mt19937_64 rng(7);
  for (int k = 0; k < 100000; ++k) {
    const uint64_t v = rng() >> (rng() % 64);
    const size_t i = Histogram::BucketIndex(v);
    ASSERT_GE(v, Histogram::BucketLow(i));
    ASSERT_LT(v - Histogram::BucketLow(i), Histogram::BucketWidth(i));
    // Width at most 1/64 of the bucket's values.
    if (v >= Histogram::kSubCount) {
      ASSERT_LE(Histogram::BucketWidth(i) * 64, Histogram::BucketLow(i));
    }
  }
  EXPECT_EQ(Histogram::BucketIndex(0), 0u);
  EXPECT_EQ(Histogram::BucketIndex(127), 127u);
  EXPECT_EQ(Histogram::BucketIndex(128), 128u);
  EXPECT_EQ(Histogram::BucketIndex(129), 128u);  // Width 2 from 128.
  EXPECT_EQ(Histogram::BucketIndex(130), 129u);
}

TEST(HistogramTest, QuantilesWithinTheStatedRelativeError) {
  std::mt19937_64 rng(11);
  // Log-normal latencies around 300 us (in ns), with a heavy tail.
  std::lognormal_distribution<double> dist(std::log(300e3), 1.2);
  std::vector<uint64_t> values;
  Histogram h;
  for (int k = 0; k < 200000; ++k) {
    const uint64_t v = static_cast<uint64_t>(dist(rng));
    values.push_back(v);
    h.Record(v);
  }
  std::sort(values.begin(), values.end());
  EXPECT_EQ(h.count(), values.size());
  EXPECT_EQ(h.min(), values.front());
  EXPECT_EQ(h.max(), values.back());
  for (double q : {0.01, 0.1, 0.5, 0.9, 0.99, 0.999, 0.9999}) {
    const size_t rank = static_cast<size_t>(std::ceil(q * values.size()));
    const double exact = static_cast<double>(values[rank - 1]);
    const double got = static_cast<double>(h.Quantile(q));
    EXPECT_LE(std::abs(got - exact), exact * Histogram::kRelativeError + 1) << "q=" << q;
  }
  EXPECT_NEAR(
      h.mean(),
      [&] {
        double s = 0;
        for (uint64_t v : values) s += static_cast<double>(v);
        return s / values.size();
      }(),
      1.0);
}

TEST(HistogramTest, SmallValuesAreExactAndMergeAddsUp) {
  Histogram a, b;
  for (uint64_t v = 0; v < 100; ++v) a.Record(v);
  b.Record(5, 100);
  EXPECT_EQ(a.Quantile(0.5), 49u);
  EXPECT_EQ(a.Quantile(0), 0u);
  EXPECT_EQ(a.Quantile(1), 99u);
  a.Merge(b);
  EXPECT_EQ(a.count(), 200u);
  EXPECT_EQ(a.Quantile(0.5), 5u);
  EXPECT_EQ(a.max(), 99u);
  Histogram empty;
  EXPECT_EQ(empty.Quantile(0.99), 0u);
  EXPECT_EQ(empty.min(), 0u);
}

}  // namespace
}  // namespace dpnav::loadtest
