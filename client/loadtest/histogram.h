// A log-linear latency histogram in the style of HdrHistogram: values below
// 2^kSubBits are counted exactly; above, each power-of-two range [2^k,
// 2^(k+1)) is split into 2^(kSubBits-1) equal buckets, so a bucket is at most
// 1/64 of its values wide and the value reported for a quantile (the bucket's
// midpoint, clamped to the exact min and max) is within 1/128 (0.8%) of a
// value that was recorded. Covers 0 .. 2^63 with ~3.7k counters (30 KB).
//
// Not thread-safe: guard it (the load tester records under a mutex) or keep
// one per thread and Merge().
#ifndef DPNAV_CLIENT_LOADTEST_HISTOGRAM_H_
#define DPNAV_CLIENT_LOADTEST_HISTOGRAM_H_

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace dpnav::loadtest {

class Histogram {
 public:
  static constexpr int kSubBits = 7;  // 128 exact values, then 64 buckets per octave.
  static constexpr uint64_t kSubCount = uint64_t{1} << kSubBits;
  static constexpr uint64_t kHalf = kSubCount / 2;
  // The largest relative distance between a reported and a recorded value.
  static constexpr double kRelativeError = 1.0 / kSubCount;

  Histogram() : counts_(BucketIndex(std::numeric_limits<uint64_t>::max()) + 1, 0) {}

  void Record(uint64_t value, uint64_t count = 1) {
    if (count == 0) return;
    counts_[BucketIndex(value)] += count;
    total_ += count;
    min_ = std::min(min_, value);
    max_ = std::max(max_, value);
    sum_ += static_cast<double>(value) * static_cast<double>(count);
  }

  void Merge(const Histogram& other) {
    for (size_t i = 0; i < counts_.size(); ++i) counts_[i] += other.counts_[i];
    total_ += other.total_;
    min_ = std::min(min_, other.min_);
    max_ = std::max(max_, other.max_);
    sum_ += other.sum_;
  }

  uint64_t count() const { return total_; }
  uint64_t min() const { return total_ == 0 ? 0 : min_; }
  uint64_t max() const { return max_; }
  double mean() const { return total_ == 0 ? 0 : sum_ / static_cast<double>(total_); }

  // The value at quantile q in [0, 1] (0: min, 1: max): the smallest bucket
  // holding at least ceil(q * count) values, reported by its midpoint.
  uint64_t Quantile(double q) const {
    if (total_ == 0) return 0;
    if (!(q > 0)) return min();
    if (q >= 1) return max_;
    uint64_t rank = static_cast<uint64_t>(std::ceil(q * static_cast<double>(total_)));
    rank = std::clamp<uint64_t>(rank, 1, total_);
    uint64_t seen = 0;
    for (size_t i = 0; i < counts_.size(); ++i) {
      seen += counts_[i];
      if (seen >= rank) return std::clamp(BucketMid(i), min(), max_);
    }
    return max_;
  }

  // Bucket arithmetic (public for tests).
  static size_t BucketIndex(uint64_t v) {
    if (v < kSubCount) return static_cast<size_t>(v);
    const int msb = 63 - std::countl_zero(v);  // >= kSubBits.
    const int shift = msb - (kSubBits - 1);    // >= 1; v >> shift in [64, 128).
    const uint64_t mantissa = v >> shift;
    return static_cast<size_t>(kSubCount + (shift - 1) * kHalf + (mantissa - kHalf));
  }
  static uint64_t BucketLow(size_t index) {
    if (index < kSubCount) return index;
    const uint64_t k = index - kSubCount;
    const int shift = static_cast<int>(k / kHalf) + 1;
    const uint64_t mantissa = kHalf + k % kHalf;
    return mantissa << shift;
  }
  static uint64_t BucketWidth(size_t index) {
    if (index < kSubCount) return 1;
    return uint64_t{1} << (static_cast<int>((index - kSubCount) / kHalf) + 1);
  }
  static uint64_t BucketMid(size_t index) {
    return BucketLow(index) + (BucketWidth(index) - 1) / 2;
  }

 private:
  std::vector<uint64_t> counts_;
  uint64_t total_ = 0;
  uint64_t min_ = std::numeric_limits<uint64_t>::max();
  uint64_t max_ = 0;
  double sum_ = 0;
};

}  // namespace dpnav::loadtest

#endif  // DPNAV_CLIENT_LOADTEST_HISTOGRAM_H_
