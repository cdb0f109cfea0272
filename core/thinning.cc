#include "core/thinning.h"

#include <array>
#include <cstddef>
#include <cstring>

namespace dpnav {
namespace {

// Pixel byte in the padded working image.
constexpr uint8_t kFg = 1;         // Currently foreground.
constexpr uint8_t kOrig = 2;       // Foreground in the input (pinch tests).
constexpr uint8_t kQueued = 4;     // Already in the list being built.
constexpr uint8_t kPendShift = 3;  // Two bits: evaluations still owed (0..2).
constexpr uint8_t kPendMask = 3 << kPendShift;

// Lookup-table bits.
constexpr uint8_t kZs1 = 1;        // Marked in sub-iteration 1.
constexpr uint8_t kZs2 = 2;        // Marked in sub-iteration 2.
constexpr uint8_t kSimple = 4;     // 8-simple: deleting keeps topology.
constexpr uint8_t kRemovable = 8;  // 8-simple and not an end point.

struct Tables {
  std::array<uint8_t, 256> lut{};
  std::array<uint8_t, 16> pinch_keep{};  // Original 4-neighbours -> kept bits.
};

const Tables& GetTables() {
  static const Tables tables = [] {
    Tables t;
    for (int idx = 0; idx < 256; ++idx) {
      int b[8];
      int count = 0;
      for (int k = 0; k < 8; ++k) {
        b[k] = (idx >> k) & 1;
        count += b[k];
      }
      int transitions = 0;
      for (int k = 0; k < 8; ++k) transitions += (b[k] == 0 && b[(k + 1) % 8] == 1) ? 1 : 0;
      const int p2 = b[0], p4 = b[2], p6 = b[4], p8 = b[6];
      const bool zs_common = count >= 2 && count <= 6 && transitions == 1;
      uint8_t v = 0;
      if (zs_common && p2 * p4 * p6 == 0 && p4 * p6 * p8 == 0) v |= kZs1;
      if (zs_common && p2 * p4 * p8 == 0 && p2 * p6 * p8 == 0) v |= kZs2;
      // 8-components of ring pixels: ring neighbours are adjacent, and so are
      // two 4-neighbours one corner apart (N-E, E-S, S-W, W-N).
      int parent[8];
      for (int k = 0; k < 8; ++k) parent[k] = k;
      auto find = [&](int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      auto unite = [&](int x, int y) {
        if (b[x] && b[y]) parent[find(x)] = find(y);
      };
      for (int k = 0; k < 8; ++k) unite(k, (k + 1) % 8);
      for (int k = 0; k < 8; k += 2) unite(k, (k + 2) % 8);
      int components = 0;
      for (int k = 0; k < 8; ++k) components += (b[k] && find(k) == k) ? 1 : 0;
      const bool four_bg = !(p2 && p4 && p6 && p8);
      if (components == 1 && four_bg) v |= kSimple;
      if (components == 1 && four_bg && count >= 2) v |= kRemovable;
      t.lut[idx] = v;
    }
    // Original 4-neighbours as bits 0 N, 1 E, 2 S, 3 W.
    for (int o = 0; o < 16; ++o) {
      const bool n = o & 1, e = o & 2, s = o & 4, w = o & 8;
      uint8_t keep = 0x55;  // The 4-neighbours always count.
      if (n || e) keep |= 1 << 1;
      if (e || s) keep |= 1 << 3;
      if (s || w) keep |= 1 << 5;
      if (w || n) keep |= 1 << 7;
      t.pinch_keep[o] = keep;
    }
    return t;
  }();
  return tables;
}

class Thinner {
 public:
  Thinner(int width, int height, bool pinch)
      : w_(width),
        h_(height),
        stride_(static_cast<ptrdiff_t>(width) + 2),
        pinch_(pinch),
        tables_(GetTables()) {
    off_[0] = -stride_;
    off_[1] = -stride_ + 1;
    off_[2] = 1;
    off_[3] = stride_ + 1;
    off_[4] = stride_;
    off_[5] = stride_ - 1;
    off_[6] = -1;
    off_[7] = -stride_ - 1;
    img_.assign(static_cast<size_t>(stride_) * (h_ + 2), 0);
  }

  void Load(const std::vector<uint8_t>& image) {
    for (int j = 0; j < h_; ++j) {
      const uint8_t* src = &image[static_cast<size_t>(j) * w_];
      uint8_t* dst = &img_[static_cast<size_t>(j + 1) * stride_ + 1];
      for (int i = 0; i < w_; ++i) dst[i] = src[i] ? (kFg | kOrig) : 0;
    }
  }

  void Store(std::vector<uint8_t>* image) const {
    for (int j = 0; j < h_; ++j) {
      uint8_t* dst = &(*image)[static_cast<size_t>(j) * w_];
      const uint8_t* src = &img_[static_cast<size_t>(j + 1) * stride_ + 1];
      for (int i = 0; i < w_; ++i) dst[i] = src[i] & kFg;
    }
  }

  // The (pinch-masked) neighbourhood of padded pixel p, unrolled.
  uint8_t Neighbourhood(size_t p) const {
    const uint8_t* c = &img_[p];
    const uint8_t* up = c - stride_;
    const uint8_t* dn = c + stride_;
    const unsigned n = up[0], ne = up[1], e = c[1], se = dn[1], s = dn[0], sw = dn[-1], w = c[-1],
                   nw = up[-1];
    uint8_t idx =
        static_cast<uint8_t>((n & kFg) | (ne & kFg) << 1 | (e & kFg) << 2 | (se & kFg) << 3 |
                             (s & kFg) << 4 | (sw & kFg) << 5 | (w & kFg) << 6 | (nw & kFg) << 7);
    if (pinch_) {
      // Original 4-neighbours (kOrig is bit 1) as bits 0 N, 1 E, 2 S, 3 W.
      const unsigned orig = (n & kOrig) >> 1 | (e & kOrig) | (s & kOrig) << 1 | (w & kOrig) << 2;
      idx &= tables_.pinch_keep[orig];
    }
    return idx;
  }
  uint8_t Lut(size_t p) const { return tables_.lut[Neighbourhood(p)]; }

  static void SetPending(uint8_t* b, int n) {
    *b = static_cast<uint8_t>((*b & ~kPendMask) | (n << kPendShift));
  }
  static int Pending(uint8_t b) { return (b & kPendMask) >> kPendShift; }

  // Queues the foreground neighbours of a deleted pixel for two evaluations.
  void Touch(size_t p, std::vector<uint32_t>* next) {
    for (int k = 0; k < 8; ++k) {
      const size_t q = p + off_[k];
      uint8_t& b = img_[q];
      if (!(b & kFg)) continue;
      SetPending(&b, 2);
      if (!(b & kQueued)) {
        b |= kQueued;
        next->push_back(static_cast<uint32_t>(q));
      }
    }
  }

  // A pixel that was evaluated and not deleted owes one evaluation less;
  // it stays listed while it owes one.
  void Evaluated(uint32_t p, std::vector<uint32_t>* next) {
    uint8_t& b = img_[p];
    const int pend = Pending(b) - 1;
    SetPending(&b, pend > 0 ? pend : 0);
    if (pend > 0 && !(b & kQueued)) {
      b |= kQueued;
      next->push_back(p);
    }
  }

  // Deletes the marked pixels that are still 8-simple, in order.
  void DeleteMarked(const std::vector<uint32_t>& marked, std::vector<uint32_t>* next,
                    ThinningStats* stats) {
    for (uint32_t p : marked) {
      if (!(Lut(p) & kSimple)) {  // Topology guard.
        Evaluated(p, next);
        continue;
      }
      img_[p] &= static_cast<uint8_t>(~kFg);
      ++stats->pixels_deleted;
      Touch(p, next);
    }
    for (uint32_t q : *next) img_[q] &= static_cast<uint8_t>(~kQueued);
  }

  bool RunZhangSuen(ThinningStats* stats, const StopCondition& stop) {
    std::vector<uint32_t> cur, next, marked;
    // Sub-iteration 1 scans the whole image (interior pixels are never
    // marked); every border pixel it keeps is evaluated once more.
    for (int j = 1; j <= h_; ++j) {
      const size_t row = static_cast<size_t>(j) * stride_;
      for (int i = 1; i <= w_; ++i) {
        const size_t p = row + i;
        if (!(img_[p] & kFg)) continue;
        const uint8_t idx = Neighbourhood(p);
        if (idx == 0xFF) continue;
        ++stats->pixels_visited;
        SetPending(&img_[p], 2);
        if (tables_.lut[idx] & kZs1) {
          marked.push_back(static_cast<uint32_t>(p));
        } else {
          Evaluated(static_cast<uint32_t>(p), &next);
        }
      }
    }
    DeleteMarked(marked, &next, stats);
    cur.swap(next);
    int sub = 1;
    while (!cur.empty()) {
      if (stop.ShouldStop()) return false;
      const uint8_t bit = (sub % 2 == 0) ? kZs1 : kZs2;
      marked.clear();
      next.clear();
      // Parallel marking: every test sees the image as it was when the
      // sub-iteration began.
      for (uint32_t p : cur) {
        if (!(img_[p] & kFg)) continue;
        ++stats->pixels_visited;
        if (Lut(p) & bit) {
          marked.push_back(p);
        } else {
          Evaluated(p, &next);
        }
      }
      DeleteMarked(marked, &next, stats);
      cur.swap(next);
      ++sub;
    }
    stats->iterations = (sub + 1) / 2;
    return true;
  }

  bool RunCleanup(ThinningStats* stats, const StopCondition& stop) {
    std::vector<uint32_t> work;
    // Skip 8 pixels at a time while none has the foreground bit.
    for (int j = 1; j <= h_; ++j) {
      const size_t row = static_cast<size_t>(j) * stride_;
      int i = 1;
      for (; i + 8 <= w_ + 1; i += 8) {
        uint64_t word;
        std::memcpy(&word, &img_[row + i], 8);
        if ((word & 0x0101010101010101ull) == 0) continue;
        for (int b = 0; b < 8; ++b) {
          const size_t p = row + i + b;
          if (img_[p] & kFg) {
            img_[p] |= kQueued;
            work.push_back(static_cast<uint32_t>(p));
          }
        }
      }
      for (; i <= w_; ++i) {
        const size_t p = row + i;
        if (img_[p] & kFg) {
          img_[p] |= kQueued;
          work.push_back(static_cast<uint32_t>(p));
        }
      }
    }
    if (stop.ShouldStop()) return false;
    // Sequential deletion of simple non-end pixels; neighbours of a deleted
    // pixel are looked at again. Each deletion removes a pixel, so this ends.
    size_t head = 0;
    while (head < work.size()) {
      const uint32_t p = work[head++];
      uint8_t& b = img_[p];
      b &= static_cast<uint8_t>(~kQueued);
      if (!(b & kFg)) continue;
      ++stats->pixels_visited;
      if (!(Lut(p) & kRemovable)) continue;
      b &= static_cast<uint8_t>(~kFg);
      ++stats->cleanup_deleted;
      for (int k = 0; k < 8; ++k) {
        const size_t q = p + off_[k];
        if ((img_[q] & kFg) && !(img_[q] & kQueued)) {
          img_[q] |= kQueued;
          work.push_back(static_cast<uint32_t>(q));
        }
      }
      if (head > (size_t{1} << 20) && head * 2 > work.size()) {
        work.erase(work.begin(), work.begin() + static_cast<ptrdiff_t>(head));
        head = 0;
      }
    }
    return true;
  }

 private:
  int w_, h_;
  ptrdiff_t stride_;
  bool pinch_;
  const Tables& tables_;
  ptrdiff_t off_[8];
  std::vector<uint8_t> img_;
};

}  // namespace

namespace thinning_internal {
bool IsRemovable(uint8_t neighbourhood) {
  return (GetTables().lut[neighbourhood] & kRemovable) != 0;
}
uint8_t MaskPinchedCorners(uint8_t neighbourhood, uint8_t original) {
  const int o = (original & 1) | (((original >> 2) & 1) << 1) | (((original >> 4) & 1) << 2) |
                (((original >> 6) & 1) << 3);
  return neighbourhood & GetTables().pinch_keep[o];
}
}  // namespace thinning_internal

bool ThinZhangSuen(std::vector<uint8_t>* image, int width, int height, ThinningStats* stats,
                   const StopCondition& stop) {
  return ThinZhangSuen(image, width, height, ThinningOptions{}, stats, stop);
}

bool ThinZhangSuen(std::vector<uint8_t>* image, int width, int height,
                   const ThinningOptions& options, ThinningStats* stats,
                   const StopCondition& stop) {
  ThinningStats local;
  ThinningStats* st = stats ? stats : &local;
  *st = ThinningStats{};
  if (width <= 0 || height <= 0 ||
      image->size() < static_cast<size_t>(width) * static_cast<size_t>(height)) {
    return true;  // Nothing to thin (callers validate sizes).
  }
  Thinner thinner(width, height, options.diagonal_pinch_blocked);
  thinner.Load(*image);
  bool ok = thinner.RunZhangSuen(st, stop);
  if (ok && options.cleanup) ok = thinner.RunCleanup(st, stop);
  thinner.Store(image);
  return ok;
}

}  // namespace dpnav
