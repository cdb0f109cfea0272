#include "core/planning/thinning.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstring>
#include <utility>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dpnav {
namespace {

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

// The image as bit rows: bit b of word w of a row is pixel 64 w + b. One zero
// row above and below and one zero word left and right of every row, so the
// neighbour words of every pixel exist.
class BitImage {
 public:
  BitImage(int width, int height)
      : w_(width),
        h_(height),
        nw_((width + 63) / 64),
        stride_(static_cast<size_t>(nw_) + 2),
        bits_(stride_ * (static_cast<size_t>(height) + 2), 0) {}

  int width() const { return w_; }
  int height() const { return h_; }
  int words() const { return nw_; }
  size_t stride() const { return stride_; }
  // Index of word w (-1..words()) of row j (-1..height()).
  size_t Index(int j, int w) const {
    return static_cast<size_t>(j + 1) * stride_ + static_cast<size_t>(w + 1);
  }
  uint64_t* data() { return bits_.data(); }
  const uint64_t* data() const { return bits_.data(); }
  bool Get(int i, int j) const { return (bits_[Index(j, i >> 6)] >> (i & 63)) & 1; }

  void Load(const std::vector<uint8_t>& image) {
    for (int j = 0; j < h_; ++j) {
      const uint8_t* src = &image[static_cast<size_t>(j) * w_];
      uint64_t* dst = &bits_[Index(j, 0)];
      int i = 0;
#if defined(__SSE2__)
      const __m128i zero = _mm_setzero_si128();
      for (; i + 64 <= w_; i += 64) {
        uint64_t word = 0;
        for (int q = 0; q < 4; ++q) {
          const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + i + 16 * q));
          const uint32_t zero_mask =
              static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(v, zero)));
          word |= static_cast<uint64_t>(~zero_mask & 0xFFFFu) << (16 * q);
        }
        dst[i >> 6] = word;
      }
#endif
      for (; i < w_; ++i) {
        if (src[i]) dst[i >> 6] |= uint64_t{1} << (i & 63);
      }
    }
  }

  // Writes 1 for set pixels and 0 elsewhere.
  void Store(std::vector<uint8_t>* image) const {
    std::memset(image->data(), 0, static_cast<size_t>(w_) * h_);
    for (int j = 0; j < h_; ++j) {
      uint8_t* dst = &(*image)[static_cast<size_t>(j) * w_];
      const uint64_t* src = &bits_[Index(j, 0)];
      for (int w = 0; w < nw_; ++w) {
        for (uint64_t x = src[w]; x != 0; x &= x - 1) {
          dst[64 * w + std::countr_zero(x)] = 1;
        }
      }
    }
  }

 private:
  int w_, h_, nw_;
  size_t stride_;
  std::vector<uint64_t> bits_;
};

// West / east neighbour planes of a row word x with its left / right words.
inline uint64_t WestOf(uint64_t x, uint64_t left) { return (x << 1) | (left >> 63); }
inline uint64_t EastOf(uint64_t x, uint64_t right) { return (x >> 1) | (right << 63); }

// Bit-parallel neighbourhood of 64 pixels: ring planes b[0..7] (N, NE, E, SE,
// S, SW, W, NW), diagonals already masked for pinches.
struct Ring {
  uint64_t b[8];
};

// At least two of the eight planes set.
inline uint64_t AtLeastTwo(const uint64_t* x) {
  uint64_t one = 0, two = 0;
  for (int k = 0; k < 8; ++k) {
    two |= one & x[k];
    one |= x[k];
  }
  return two;
}

// The lookup table's kZs1 / kZs2 bit as boolean algebra: 2 <= B <= 6, one
// 0 -> 1 transition around the ring, and the sub-iteration's products.
inline uint64_t ZsMarked(const Ring& r, bool first) {
  const uint64_t* b = r.b;
  uint64_t nb[8], t[8];
  for (int k = 0; k < 8; ++k) nb[k] = ~b[k];
  for (int k = 0; k < 8; ++k) t[k] = nb[k] & b[(k + 1) & 7];
  uint64_t one = 0, two = 0;
  for (int k = 0; k < 8; ++k) {
    two |= one & t[k];
    one |= t[k];
  }
  const uint64_t a_is_one = one & ~two;
  const uint64_t count_ok = AtLeastTwo(b) & AtLeastTwo(nb);
  const uint64_t prod = first ? ~(b[0] & b[2] & b[4]) & ~(b[2] & b[4] & b[6])
                              : ~(b[0] & b[2] & b[6]) & ~(b[0] & b[4] & b[6]);
  return a_is_one & count_ok & prod;
}

// The lookup table's kSimple bit: exactly one 8-component of ring pixels and a
// background 4-neighbour. Yokoi's 8-connectivity number: the count over the
// 4-neighbours k of (not b_k) and (b_{k+1} or b_{k+2}); simple iff it is 1.
inline uint64_t Simple(const Ring& r) {
  const uint64_t* b = r.b;
  uint64_t one = 0, two = 0;
  for (int k = 0; k < 8; k += 2) {
    const uint64_t t = ~b[k] & (b[k + 1] | b[(k + 2) & 7]);
    two |= one & t;
    one |= t;
  }
  return one & ~two;
}

class Thinner {
 public:
  Thinner(int width, int height, bool pinch)
      : img_(width, height), orig_(width, height), pinch_(pinch), tables_(GetTables()) {}

  void Load(const std::vector<uint8_t>& image) {
    img_.Load(image);
    if (pinch_) orig_ = img_;
  }
  void Store(std::vector<uint8_t>* image) const { img_.Store(image); }

  // Ring planes of word w in row j: `up` and `dn` are the rows above and
  // below (words w-1, w, w+1), `west` the west plane of row j itself.
  void MakeRing(const uint64_t* up, const uint64_t* mid, const uint64_t* dn, uint64_t west,
                size_t idx, Ring* r) const {
    r->b[0] = up[0];
    r->b[1] = EastOf(up[0], up[1]);
    r->b[2] = EastOf(mid[0], mid[1]);
    r->b[3] = EastOf(dn[0], dn[1]);
    r->b[4] = dn[0];
    r->b[5] = WestOf(dn[0], dn[-1]);
    r->b[6] = west;
    r->b[7] = WestOf(up[0], up[-1]);
    if (pinch_) {
      const uint64_t* o = orig_.data() + idx;
      const size_t s = orig_.stride();
      const uint64_t on = o[-static_cast<ptrdiff_t>(s)], os = o[s];
      const uint64_t oe = EastOf(o[0], o[1]), ow = WestOf(o[0], o[-1]);
      r->b[1] &= on | oe;
      r->b[3] &= oe | os;
      r->b[5] &= os | ow;
      r->b[7] &= ow | on;
    }
  }

  // Zhang-Suen sub-iterations until two in a row delete nothing. Every
  // sub-iteration is equivalent to a full pass: mark by the lookup table on
  // the image as it was when the sub-iteration began, then delete the marked
  // pixels in raster order, each only if still 8-simple. Only words near a
  // deletion of the last two sub-iterations are evaluated (any other pixel
  // was already evaluated with this sub-iteration's table on the same
  // neighbourhood and not marked).
  bool RunZhangSuen(ThinningStats* stats, const StopCondition& stop) {
    const int H = img_.height(), NW = img_.words();
    const size_t nwords = img_.stride() * (static_cast<size_t>(H) + 2);
    // Candidates (pixels next to a deletion) for the next two sub-iterations;
    // a deletion in sub-iteration s adds to both; slot s & 1 is read (and
    // cleared) by sub-iteration s.
    std::vector<uint64_t> cand[2] = {std::vector<uint64_t>(nwords, 0),
                                     std::vector<uint64_t>(nwords, 0)};
    // Per row, bit g: words [g G, (g + 1) G) may hold candidates.
    group_words_ = (NW + 63) / 64;
    std::vector<uint64_t> row_cand[2] = {std::vector<uint64_t>(H + 2, 0),
                                         std::vector<uint64_t>(H + 2, 0)};
    uint64_t del_prev = 0;
    int sub = 0;
    while (true) {
      ++sub;
      if (sub > 1 && stop.ShouldStop()) return false;
      const SubIteration it{(sub & 1) == 1,
                            sub <= 2,
                            cand[sub & 1].data(),
                            row_cand[sub & 1].data(),
                            cand[(sub + 1) & 1].data(),
                            row_cand[(sub + 1) & 1].data()};
      const uint64_t visited = MarkPhase(it);
      stats->pixels_visited += visited;
      const uint64_t deleted = DeletePhase(it);
      stats->pixels_deleted += deleted;
      const bool image_empty = sub == 1 && visited == 0;
      if (image_empty || (sub >= 2 && deleted == 0 && del_prev == 0)) break;
      del_prev = deleted;
    }
    stats->iterations = (sub + 1) / 2;
    return true;
  }

  static uint64_t PopCount(uint64_t x) {  // No popcnt instruction assumed.
    x = x - ((x >> 1) & 0x5555555555555555ull);
    x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    return (x * 0x0101010101010101ull) >> 56;
  }
  // True when x has at most n set bits.
  static bool AtMost(uint64_t x, int n) {
    for (int k = 0; k < n && x != 0; ++k) x &= x - 1;
    return (x & (x - 1)) == 0;
  }

  // The 8-bit (pinch-masked) neighbourhood of bit b of word idx.
  [[gnu::always_inline]] uint8_t PixelRing(size_t idx, int b) const {
    const size_t S = img_.stride();
    const uint64_t* m = img_.data() + idx;
    const unsigned u = Tri(m - S, b), c = Tri(m, b), d = Tri(m + S, b);
    // Tri bits: 0 west, 1 centre, 2 east.
    uint8_t ring = static_cast<uint8_t>((u >> 1 & 1) | (u >> 2 & 1) << 1 | (c >> 2 & 1) << 2 |
                                        (d >> 2 & 1) << 3 | (d >> 1 & 1) << 4 | (d & 1) << 5 |
                                        (c & 1) << 6 | (u & 1) << 7);
    if (pinch_) {
      const uint64_t* o = orig_.data() + idx;
      const unsigned ou = Tri(o - S, b), oc = Tri(o, b), od = Tri(o + S, b);
      const unsigned orig = (ou >> 1 & 1) | (oc >> 2 & 1) << 1 | (od >> 1 & 1) << 2 | (oc & 1) << 3;
      ring &= tables_.pinch_keep[orig];
    }
    return ring;
  }
  // Bits b-1, b, b+1 of a row word (with its neighbour words) as bits 0..2.
  [[gnu::always_inline]] static unsigned Tri(const uint64_t* w, int b) {
    if (b >= 1 && b <= 62) return static_cast<unsigned>(w[0] >> (b - 1)) & 7;
    if (b == 0) return static_cast<unsigned>((w[-1] >> 63) | (w[0] & 3) << 1);
    return static_cast<unsigned>((w[0] >> 62) | (w[1] & 1) << 2);
  }

  bool RunCleanup(ThinningStats* stats, const StopCondition& stop) {
    const int W = img_.width(), H = img_.height(), NW = img_.words();
    // Pixels as (j << 32 | i); queued flags as a bit image.
    BitImage queued(W, H);
    std::vector<uint64_t> work;
    for (int j = 0; j < H; ++j) {
      const uint64_t* src = img_.data() + img_.Index(j, 0);
      uint64_t* q = queued.data() + queued.Index(j, 0);
      for (int w = 0; w < NW; ++w) {
        q[w] = src[w];
        for (uint64_t x = src[w]; x != 0; x &= x - 1) {
          work.push_back(static_cast<uint64_t>(j) << 32 |
                         static_cast<uint32_t>(64 * w + std::countr_zero(x)));
        }
      }
    }
    if (stop.ShouldStop()) return false;
    auto bit = [](BitImage& im, int i, int j) -> uint64_t& {
      return im.data()[im.Index(j, i >> 6)];
    };
    const int di[8] = {0, 1, 1, 1, 0, -1, -1, -1};
    const int dj[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
    // Sequential deletion of simple non-end pixels; neighbours of a deleted
    // pixel are looked at again. Each deletion removes a pixel, so this ends.
    size_t head = 0;
    while (head < work.size()) {
      const uint64_t p = work[head++];
      const int i = static_cast<int>(p & 0xFFFFFFFFu), j = static_cast<int>(p >> 32);
      const uint64_t mask = uint64_t{1} << (i & 63);
      bit(queued, i, j) &= ~mask;
      if (!(bit(img_, i, j) & mask)) continue;
      ++stats->pixels_visited;
      if (!(tables_.lut[PixelRing(img_.Index(j, i >> 6), i & 63)] & kRemovable)) continue;
      bit(img_, i, j) &= ~mask;
      ++stats->cleanup_deleted;
      for (int k = 0; k < 8; ++k) {
        const int ii = i + di[k], jj = j + dj[k];
        if (ii < 0 || jj < 0 || ii >= W || jj >= H) continue;
        const uint64_t m2 = uint64_t{1} << (ii & 63);
        if ((bit(img_, ii, jj) & m2) && !(bit(queued, ii, jj) & m2)) {
          bit(queued, ii, jj) |= m2;
          work.push_back(static_cast<uint64_t>(jj) << 32 | static_cast<uint32_t>(ii));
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
  // One Zhang-Suen sub-iteration: which of the two passes, whether every
  // word is evaluated (the first two) or only candidates, and the candidate
  // words and rows it reads (cs, rs) and those of the next one (cn, rn).
  struct SubIteration {
    bool first;
    bool all;
    uint64_t* cs;
    uint64_t* rs;
    uint64_t* cn;
    uint64_t* rn;
  };

  // Phase 1: marks (into marks_) on the image as it is now, in raster
  // order. Returns the pixels evaluated.
  uint64_t MarkPhase(const SubIteration& it) {
    const int H = img_.height(), NW = img_.words(), G = group_words_;
    marks_.clear();
    uint64_t visited = 0;
    for (int j = 0; j < H; ++j) {
      const size_t row = img_.Index(j, 0);
      if (it.all) {
        for (int w = 0; w < NW; ++w) MarkWord(it, row + w, &visited);
        continue;
      }
      uint64_t groups = it.rs[j + 1];
      it.rs[j + 1] = 0;
      for (; groups != 0; groups &= groups - 1) {
        const int g = std::countr_zero(groups);
        const int w1 = std::min(NW, (g + 1) * G);
        for (int w = g * G; w < w1; ++w) MarkWord(it, row + w, &visited);
      }
    }
    if (!it.all) {  // Candidates on the pad rows / words are never read.
      it.rs[0] = it.rs[H + 1] = 0;
    }
    return visited;
  }

  // The marks of word idx; a word with few candidates is evaluated pixel by
  // pixel.
  void MarkWord(const SubIteration& it, size_t idx, uint64_t* visited) {
    const size_t S = img_.stride();
    const uint64_t* bits = img_.data();
    uint64_t cand_w = ~uint64_t{0};
    if (!it.all) {
      cand_w = it.cs[idx];
      if (cand_w == 0) return;
      it.cs[idx] = 0;
    }
    const uint64_t x = bits[idx];
    const uint64_t c = x & cand_w;
    if (c == 0) return;
    uint64_t m = 0;
    if (!it.all && AtMost(c, kScalarLimit)) {
      const uint8_t bit = it.first ? kZs1 : kZs2;
      for (uint64_t q = c; q != 0; q &= q - 1) {
        const int b = std::countr_zero(q);
        ++*visited;
        if (tables_.lut[PixelRing(idx, b)] & bit) m |= uint64_t{1} << b;
      }
    } else {
      const uint64_t* mid = bits + idx;
      Ring r;
      MakeRing(mid - S, mid, mid + S, WestOf(mid[0], mid[-1]), idx, &r);
      *visited += PopCount(x);
      m = x & ZsMarked(r, it.first);
    }
    if (m != 0) marks_.push_back({idx, m});
  }

  // Phase 2: deletes the marked pixels in raster order and makes their
  // neighbourhoods candidates. Returns the pixels deleted.
  uint64_t DeletePhase(const SubIteration& it) {
    uint64_t deleted = 0;
    for (const auto& [idx, m] : marks_) {
      const uint64_t d = DeleteInWord(idx, m);
      if (d == 0) continue;
      deleted += PopCount(d);
      AddCandidates(it, idx, d);
    }
    return deleted;
  }

  // Deletes the still-simple pixels among the marks m of word idx; returns
  // them. Rows above are final; within a word a pixel's west neighbour may
  // just have been deleted: D(i) = M(i) and (simple with W removed if
  // D(i-1), else simple with W as it was).
  uint64_t DeleteInWord(size_t idx, uint64_t m) {
    const size_t S = img_.stride();
    uint64_t* mid = img_.data() + idx;
    const uint64_t x0 = mid[0];
    uint64_t d = 0;
    if (AtMost(m, kScalarLimit)) {
      // One by one on the current image.
      for (uint64_t q = m; q != 0; q &= q - 1) {
        const int b = std::countr_zero(q);
        if (tables_.lut[PixelRing(idx, b)] & kSimple) {
          d |= uint64_t{1} << b;
          mid[0] &= ~(uint64_t{1} << b);
        }
      }
      return d;
    }
    const uint64_t west = WestOf(x0, mid[-1]);
    Ring keep, gone;
    MakeRing(mid - S, mid, mid + S, west, idx, &keep);
    gone = keep;
    gone.b[6] = west & 1;  // Bit 0's west neighbour is final already.
    const uint64_t s_keep = Simple(keep), s_gone = Simple(gone);
    d = m & s_keep;
    if ((m & (s_keep ^ s_gone)) != 0) {
      while (true) {
        const uint64_t prev = d << 1;
        const uint64_t nd = m & ((prev & s_gone) | (~prev & s_keep));
        if (nd == d) break;
        d = nd;
      }
    }
    mid[0] = x0 & ~d;
    return d;
  }

  // The 3 x 3 neighbourhoods of the pixels d deleted in word idx are
  // candidates in the next two sub-iterations.
  void AddCandidates(const SubIteration& it, size_t idx, uint64_t d) {
    const size_t S = img_.stride();
    const int NW = img_.words(), G = group_words_;
    const uint64_t dil = d | d << 1 | d >> 1;
    const size_t row = idx / S;
    for (size_t k = idx - S; k <= idx + S; k += S) {
      it.cs[k] |= dil;
      it.cn[k] |= dil;
      if (d & 1) {
        it.cs[k - 1] |= uint64_t{1} << 63;
        it.cn[k - 1] |= uint64_t{1} << 63;
      }
      if (d >> 63) {
        it.cs[k + 1] |= 1;
        it.cn[k + 1] |= 1;
      }
    }
    const int w = static_cast<int>(idx - row * S) - 1;
    uint64_t gbits = uint64_t{1} << (w / G);
    if ((d & 1) && w > 0) gbits |= uint64_t{1} << ((w - 1) / G);
    if ((d >> 63) && w + 1 < NW) gbits |= uint64_t{1} << ((w + 1) / G);
    for (size_t r = row - 1; r <= row + 1; ++r) {
      it.rs[r] |= gbits;
      it.rn[r] |= gbits;
    }
  }

  BitImage img_;
  BitImage orig_;  // The input (pinch tests); only filled when pinch_.
  bool pinch_;
  const Tables& tables_;
  static constexpr int kScalarLimit = 4;  // Candidates per word done one by one.
  // RunZhangSuen's state: the marks of the current sub-iteration (word,
  // marked bits) and the words per candidate group of a row.
  std::vector<std::pair<size_t, uint64_t>> marks_;
  int group_words_ = 1;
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
