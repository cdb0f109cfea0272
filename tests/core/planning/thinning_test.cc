// Tests of core/thinning.h: Zhang-Suen on known shapes, one-pixel width,
// topology (component and hole counts) kept on random rasters, and agreement
// with a plain full-image Zhang-Suen.
#include "core/planning/thinning.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/io/map_io.h"
#include "core/planning/raster.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> px;
  Image(int width, int height) : w(width), h(height), px(static_cast<size_t>(width) * height, 0) {}
  bool At(int i, int j) const { return i >= 0 && j >= 0 && i < w && j < h && px[j * w + i]; }
  void Set(int i, int j, uint8_t v = 1) { px[j * w + i] = v; }
  void Fill(int i0, int j0, int i1, int j1, uint8_t v = 1) {  // Inclusive.
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) Set(i, j, v);
  }
  int Count() const {
    int n = 0;
    for (uint8_t v : px) n += v ? 1 : 0;
    return n;
  }
  std::string ToString() const {
    std::string s;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) s += At(i, j) ? '#' : '.';
      s += '\n';
    }
    return s;
  }
};

const int kDi[8] = {0, 1, 1, 1, 0, -1, -1, -1};
const int kDj[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

// Are foreground pixels a and a + (di, dj) adjacent? With `pinch`, a diagonal
// step counts only when one of the two cells beside it is foreground in
// `orig`.
bool Adjacent(const Image& orig, bool pinch, int i, int j, int di, int dj) {
  if (di != 0 && dj != 0 && pinch) return orig.At(i + di, j) || orig.At(i, j + dj);
  return true;
}

// Foreground 8-components (pinch-aware), by flood fill.
int ForegroundComponents(const Image& img, const Image& orig, bool pinch) {
  std::vector<int> label(img.px.size(), -1);
  int n = 0;
  for (int s = 0; s < img.w * img.h; ++s) {
    if (!img.px[s] || label[s] >= 0) continue;
    std::vector<int> stack{s};
    label[s] = n;
    while (!stack.empty()) {
      int p = stack.back();
      stack.pop_back();
      int i = p % img.w, j = p / img.w;
      for (int k = 0; k < 8; ++k) {
        int ii = i + kDi[k], jj = j + kDj[k];
        if (!img.At(ii, jj) || !Adjacent(orig, pinch, i, j, kDi[k], kDj[k])) continue;
        int q = jj * img.w + ii;
        if (label[q] < 0) {
          label[q] = n;
          stack.push_back(q);
        }
      }
    }
    ++n;
  }
  return n;
}

// Background 4-components, the outside of the image counting as background.
int BackgroundComponents(const Image& img) {
  const int W = img.w + 2, H = img.h + 2;
  std::vector<int> label(static_cast<size_t>(W) * H, -1);
  auto bg = [&](int i, int j) { return !img.At(i - 1, j - 1); };
  int n = 0;
  for (int s = 0; s < W * H; ++s) {
    if (!bg(s % W, s / W) || label[s] >= 0) continue;
    std::vector<int> stack{s};
    label[s] = n;
    while (!stack.empty()) {
      int p = stack.back();
      stack.pop_back();
      int i = p % W, j = p / W;
      for (int k = 0; k < 8; k += 2) {
        int ii = i + kDi[k], jj = j + kDj[k];
        if (ii < 0 || jj < 0 || ii >= W || jj >= H || !bg(ii, jj)) continue;
        int q = jj * W + ii;
        if (label[q] < 0) {
          label[q] = n;
          stack.push_back(q);
        }
      }
    }
    ++n;
  }
  return n;
}

// Foreground neighbours of (i, j), pinch-aware.
int Degree(const Image& img, const Image& orig, bool pinch, int i, int j) {
  int d = 0;
  for (int k = 0; k < 8; ++k) {
    if (img.At(i + kDi[k], j + kDj[k]) && Adjacent(orig, pinch, i, j, kDi[k], kDj[k])) ++d;
  }
  return d;
}

// Independent simple-point test on the 3x3 window: deleting (i, j) keeps one
// 8-component among its adjacent neighbours (flood fill in the window), it
// has a background 4-neighbour, and it is not an end point.
bool RemovableBruteForce(const Image& img, const Image& orig, bool pinch, int i, int j) {
  std::vector<std::pair<int, int>> nb;
  for (int k = 0; k < 8; ++k) {
    if (img.At(i + kDi[k], j + kDj[k]) && Adjacent(orig, pinch, i, j, kDi[k], kDj[k])) {
      nb.push_back({i + kDi[k], j + kDj[k]});
    }
  }
  if (nb.size() < 2) return false;
  if (img.At(i, j - 1) && img.At(i + 1, j) && img.At(i, j + 1) && img.At(i - 1, j)) return false;
  std::vector<int> seen(nb.size(), 0);
  std::vector<size_t> stack{0};
  seen[0] = 1;
  while (!stack.empty()) {
    size_t a = stack.back();
    stack.pop_back();
    for (size_t b = 0; b < nb.size(); ++b) {
      if (seen[b]) continue;
      int di = nb[b].first - nb[a].first, dj = nb[b].second - nb[a].second;
      if (std::abs(di) > 1 || std::abs(dj) > 1) continue;
      if (!Adjacent(orig, pinch, nb[a].first, nb[a].second, di, dj)) continue;
      seen[b] = 1;
      stack.push_back(b);
    }
  }
  for (int s : seen)
    if (!s) return false;
  return true;
}

struct Checks {
  int components = 0;
  int endpoints = 0;
  int junction_pixels = 0;
  bool has_2x2 = false;
  int removable = 0;
};

Checks Analyse(const Image& skel, const Image& orig, bool pinch) {
  Checks c;
  c.components = ForegroundComponents(skel, orig, pinch);
  for (int j = 0; j < skel.h; ++j) {
    for (int i = 0; i < skel.w; ++i) {
      if (!skel.At(i, j)) continue;
      int d = Degree(skel, orig, pinch, i, j);
      if (d == 1) ++c.endpoints;
      if (d > 2) ++c.junction_pixels;
      if (skel.At(i + 1, j) && skel.At(i, j + 1) && skel.At(i + 1, j + 1)) c.has_2x2 = true;
      if (RemovableBruteForce(skel, orig, pinch, i, j)) ++c.removable;
    }
  }
  return c;
}

Image Thin(const Image& in, bool pinch = false, bool cleanup = true) {
  Image out = in;
  ThinningOptions o;
  o.diagonal_pinch_blocked = pinch;
  o.cleanup = cleanup;
  EXPECT_TRUE(ThinZhangSuen(&out.px, out.w, out.h, o));
  return out;
}

// Plain Zhang-Suen: full-image parallel sub-iterations until stable.
Image ReferenceZhangSuen(const Image& in) {
  Image img = in;
  bool changed = true;
  int sub = 0;
  while (changed) {
    changed = false;
    for (int pass = 0; pass < 2; ++pass, ++sub) {
      std::vector<int> del;
      for (int j = 0; j < img.h; ++j) {
        for (int i = 0; i < img.w; ++i) {
          if (!img.At(i, j)) continue;
          int p[8];
          int b = 0;
          for (int k = 0; k < 8; ++k) b += p[k] = img.At(i + kDi[k], j + kDj[k]) ? 1 : 0;
          int a = 0;
          for (int k = 0; k < 8; ++k) a += (p[k] == 0 && p[(k + 1) % 8] == 1) ? 1 : 0;
          if (b < 2 || b > 6 || a != 1) continue;
          if (pass == 0 && (p[0] * p[2] * p[4] != 0 || p[2] * p[4] * p[6] != 0)) continue;
          if (pass == 1 && (p[0] * p[2] * p[6] != 0 || p[0] * p[4] * p[6] != 0)) continue;
          del.push_back(j * img.w + i);
        }
      }
      for (int q : del) img.px[q] = 0;
      if (!del.empty()) changed = true;
    }
  }
  return img;
}

// The thinning's definition, pixel by pixel and full-image: every
// sub-iteration marks by Zhang-Suen on the (pinch-masked) neighbourhood as the
// image was when it began, then deletes the marked pixels in raster order,
// each only if still simple; it stops after two sub-iterations in a row that
// delete nothing. Then the clean-up: a FIFO over all skeleton pixels in
// raster order deleting simple non-end pixels, re-queueing the 8 neighbours
// (N, NE, E, SE, S, SW, W, NW) of each deletion. The bit-parallel
// implementation must give exactly this.
struct MaskedRing {
  int b[8];
  int count;
};
MaskedRing RingOf(const Image& img, const Image& orig, bool pinch, int i, int j) {
  MaskedRing r{};
  r.count = 0;
  for (int k = 0; k < 8; ++k) {
    r.b[k] = img.At(i + kDi[k], j + kDj[k]) && Adjacent(orig, pinch, i, j, kDi[k], kDj[k]);
    r.count += r.b[k];
  }
  return r;
}
// One 8-component among the ring pixels (3x3 geometry) and a background
// 4-neighbour.
bool SimpleRing(const MaskedRing& r) {
  if (r.b[0] && r.b[2] && r.b[4] && r.b[6]) return false;
  int label[8] = {-1, -1, -1, -1, -1, -1, -1, -1};
  int comps = 0;
  for (int s = 0; s < 8; ++s) {
    if (!r.b[s] || label[s] >= 0) continue;
    std::vector<int> stack{s};
    label[s] = comps;
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      for (int c = 0; c < 8; ++c) {
        if (!r.b[c] || label[c] >= 0) continue;
        if (std::abs(kDi[a] - kDi[c]) > 1 || std::abs(kDj[a] - kDj[c]) > 1) continue;
        label[c] = comps;
        stack.push_back(c);
      }
    }
    ++comps;
  }
  return comps == 1;
}
bool ZsMarks(const MaskedRing& r, bool first) {
  int a = 0;
  for (int k = 0; k < 8; ++k) a += (r.b[k] == 0 && r.b[(k + 1) % 8] == 1) ? 1 : 0;
  if (r.count < 2 || r.count > 6 || a != 1) return false;
  const int* p = r.b;
  if (first) return p[0] * p[2] * p[4] == 0 && p[2] * p[4] * p[6] == 0;
  return p[0] * p[2] * p[6] == 0 && p[0] * p[4] * p[6] == 0;
}
Image DefinitionThin(const Image& in, bool pinch, bool cleanup, int* iterations) {
  Image img = in;
  int sub = 0;
  int del_prev = 0;
  while (true) {
    ++sub;
    const bool first = sub % 2 == 1;
    std::vector<std::pair<int, int>> marked;
    int fg = 0;
    for (int j = 0; j < img.h; ++j) {
      for (int i = 0; i < img.w; ++i) {
        if (!img.At(i, j)) continue;
        ++fg;
        if (ZsMarks(RingOf(img, in, pinch, i, j), first)) marked.push_back({i, j});
      }
    }
    int del = 0;
    for (const auto& [i, j] : marked) {
      if (SimpleRing(RingOf(img, in, pinch, i, j))) {
        img.Set(i, j, 0);
        ++del;
      }
    }
    if ((sub == 1 && fg == 0) || (sub >= 2 && del == 0 && del_prev == 0)) break;
    del_prev = del;
  }
  *iterations = (sub + 1) / 2;
  if (!cleanup) return img;
  std::vector<int> queued(img.px.size(), 0);
  std::vector<std::pair<int, int>> work;
  for (int j = 0; j < img.h; ++j)
    for (int i = 0; i < img.w; ++i)
      if (img.At(i, j)) {
        work.push_back({i, j});
        queued[j * img.w + i] = 1;
      }
  for (size_t head = 0; head < work.size(); ++head) {
    const auto [i, j] = work[head];
    queued[j * img.w + i] = 0;
    if (!img.At(i, j)) continue;
    const MaskedRing r = RingOf(img, in, pinch, i, j);
    if (r.count < 2 || !SimpleRing(r)) continue;
    img.Set(i, j, 0);
    for (int k = 0; k < 8; ++k) {
      const int ii = i + kDi[k], jj = j + kDj[k];
      if (img.At(ii, jj) && !queued[jj * img.w + ii]) {
        queued[jj * img.w + ii] = 1;
        work.push_back({ii, jj});
      }
    }
  }
  return img;
}

void ExpectMatchesDefinition(const Image& img, bool pinch, const std::string& what) {
  for (bool cleanup : {false, true}) {
    int ref_iters = 0;
    const Image ref = DefinitionThin(img, pinch, cleanup, &ref_iters);
    Image out = img;
    ThinningOptions o;
    o.diagonal_pinch_blocked = pinch;
    o.cleanup = cleanup;
    ThinningStats st;
    ASSERT_TRUE(ThinZhangSuen(&out.px, out.w, out.h, o, &st));
    EXPECT_EQ(st.iterations, ref_iters) << what;
    int diff = 0;
    for (size_t k = 0; k < out.px.size(); ++k) diff += (out.px[k] != 0) != (ref.px[k] != 0);
    ASSERT_EQ(diff, 0) << what << " pinch " << pinch << " cleanup " << cleanup
                       << (img.w * img.h <= 20000 ? "\ninput\n" + img.ToString() : "");
  }
}

TEST(ThinningTest, BitParallelMatchesDefinitionOnRandomRasters) {
  // Widths around the 64-pixel words, noise, rooms and thin walls.
  std::mt19937 rng(11);
  const int widths[] = {1, 3, 63, 64, 65, 127, 130, 200};
  int trial = 0;
  for (int w : widths) {
    for (double density : {0.3, 0.6, 0.85, 1.0}) {
      for (int rep = 0; rep < 3; ++rep, ++trial) {
        const int h = 1 + static_cast<int>(rng() % 90);
        Image img(w, h);
        std::bernoulli_distribution coin(density);
        for (auto& v : img.px) v = coin(rng) ? 1 : 0;
        std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1), sz(1, 40);
        for (int k = 0; k < 4; ++k) {
          const int i0 = x(rng), j0 = y(rng);
          img.Fill(i0, j0, std::min(w - 1, i0 + sz(rng)), std::min(h - 1, j0 + sz(rng)),
                   static_cast<uint8_t>(k % 2 == 0));
        }
        ExpectMatchesDefinition(img, trial % 2 == 1, "random trial " + std::to_string(trial));
      }
    }
  }
}

TEST(ThinningTest, BitParallelMatchesDefinitionOnRealRasters) {
  DPNAV_REQUIRE_SHARED(shared);
  struct Case {
    std::string file;
    double resolution;
  };
  const Case cases[] = {{"/maps/movingai/den520d.map", 0},
                        {"/maps/movingai/maze-128-128-2.map", 0},
                        {"/maps/movingai/room-64-64-8.map", 0},
                        {"/maps/movingai/random-64-64-20.map", 0},
                        {"/maps/ros/depot.yaml", 0},
                        {"/worlds/paper/rect-230-s2026.json", 40},
                        {"/worlds/paper/rect-035-s2026.json", 50}};
  for (const Case& c : cases) {
    auto map = ReadMapFile(shared + c.file);
    ASSERT_TRUE(map.ok()) << c.file << ": " << map.status();
    auto raster = RasterizeMap(*map, c.resolution);
    ASSERT_TRUE(raster.ok()) << c.file;
    Image img(raster->width, raster->height);
    img.px = raster->free;
    ExpectMatchesDefinition(img, raster->diagonal_pinch_blocked, c.file);
  }
}

TEST(ThinningTest, RemovableTableMatchesBruteForce) {
  for (int idx = 0; idx < 256; ++idx) {
    Image img(3, 3);
    img.Set(1, 1);
    for (int k = 0; k < 8; ++k)
      if (idx & (1 << k)) img.Set(1 + kDi[k], 1 + kDj[k]);
    EXPECT_EQ(thinning_internal::IsRemovable(static_cast<uint8_t>(idx)),
              RemovableBruteForce(img, img, false, 1, 1))
        << "neighbourhood " << idx;
  }
}

TEST(ThinningTest, EmptyAndFullImages) {
  Image empty(7, 5);
  EXPECT_EQ(Thin(empty).Count(), 0);
  Image one(1, 1);
  one.Set(0, 0);
  EXPECT_EQ(Thin(one).Count(), 1);
  Image full(30, 20);
  full.Fill(0, 0, 29, 19);
  Image s = Thin(full);
  Checks c = Analyse(s, full, false);
  EXPECT_EQ(c.components, 1);
  EXPECT_EQ(BackgroundComponents(s), 1);
  EXPECT_EQ(c.removable, 0);
  EXPECT_FALSE(c.has_2x2);
}

TEST(ThinningTest, RectangleBecomesHorizontalLine) {
  Image img(60, 21);
  img.Fill(5, 5, 54, 15);  // 50 x 11, centre row 10.
  Image s = Thin(img);
  Checks c = Analyse(s, img, false);
  EXPECT_EQ(c.components, 1) << s.ToString();
  EXPECT_EQ(BackgroundComponents(s), 1);
  EXPECT_FALSE(c.has_2x2) << s.ToString();
  EXPECT_EQ(c.removable, 0) << s.ToString();
  // The centre row carries most of the skeleton.
  int centre = 0;
  for (int i = 0; i < img.w; ++i) centre += s.At(i, 10) ? 1 : 0;
  EXPECT_GE(centre, 30) << s.ToString();
  EXPECT_GE(c.endpoints, 2);
}

TEST(ThinningTest, RingBecomesCycle) {
  Image img(40, 40);
  img.Fill(4, 4, 35, 35);
  img.Fill(12, 12, 27, 27, 0);
  Image s = Thin(img);
  Checks c = Analyse(s, img, false);
  EXPECT_EQ(c.components, 1) << s.ToString();
  EXPECT_EQ(BackgroundComponents(s), 2) << s.ToString();  // The hole is kept.
  EXPECT_EQ(c.endpoints, 0) << s.ToString();
  EXPECT_FALSE(c.has_2x2) << s.ToString();
  EXPECT_EQ(c.removable, 0) << s.ToString();
  // Every skeleton pixel lies in the ring, between hole and outside.
  for (int j = 0; j < s.h; ++j)
    for (int i = 0; i < s.w; ++i)
      if (s.At(i, j)) {
        EXPECT_TRUE(img.At(i, j));
      }
}

TEST(ThinningTest, LShape) {
  Image img(40, 40);
  img.Fill(5, 5, 14, 34);   // Vertical bar.
  img.Fill(5, 25, 34, 34);  // Horizontal bar.
  Image s = Thin(img);
  Checks c = Analyse(s, img, false);
  EXPECT_EQ(c.components, 1) << s.ToString();
  EXPECT_EQ(BackgroundComponents(s), 1) << s.ToString();
  EXPECT_GE(c.endpoints, 2) << s.ToString();
  EXPECT_LE(c.endpoints, 3) << s.ToString();
  EXPECT_FALSE(c.has_2x2) << s.ToString();
  EXPECT_EQ(c.removable, 0) << s.ToString();
  // Both arms are represented: skeleton near the top and near the right end.
  bool top = false, right = false;
  for (int j = 0; j < s.h; ++j)
    for (int i = 0; i < s.w; ++i) {
      if (s.At(i, j) && j < 15) top = true;
      if (s.At(i, j) && i > 25) right = true;
    }
  EXPECT_TRUE(top && right) << s.ToString();
}

TEST(ThinningTest, TwoBlobsStayTwo) {
  Image img(50, 20);
  img.Fill(2, 2, 20, 17);
  img.Fill(25, 4, 47, 15);
  Image s = Thin(img);
  EXPECT_EQ(Analyse(s, img, false).components, 2) << s.ToString();
}

TEST(ThinningTest, SmallBlobsLeaveAPixel) {
  for (int w = 1; w <= 4; ++w) {
    for (int h = 1; h <= 4; ++h) {
      Image img(8, 8);
      img.Fill(2, 2, 1 + w, 1 + h);
      Image s = Thin(img);
      Checks c = Analyse(s, img, false);
      EXPECT_EQ(c.components, 1) << w << "x" << h << "\n" << s.ToString();
      EXPECT_EQ(c.removable, 0) << w << "x" << h << "\n" << s.ToString();
      EXPECT_FALSE(c.has_2x2) << w << "x" << h << "\n" << s.ToString();
    }
  }
}

TEST(ThinningTest, DiagonalPinchSeparatesOnlyWhenAsked) {
  // Two blocks touching only at a corner: one component under 8-adjacency,
  // two when the pinch separates them (grid-map semantics).
  Image img(20, 20);
  img.Fill(2, 2, 9, 9);
  img.Fill(10, 10, 17, 17);
  EXPECT_EQ(Analyse(Thin(img, false), img, false).components, 1);
  Image s = Thin(img, true);
  Checks c = Analyse(s, img, true);
  EXPECT_EQ(c.components, 2) << s.ToString();
  EXPECT_EQ(c.removable, 0) << s.ToString();
}

TEST(ThinningTest, MatchesPlainZhangSuenWithoutCleanup) {
  // Shapes where plain Zhang-Suen keeps topology: the border-list version
  // must give the very same skeleton.
  std::mt19937 rng(7);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Image img(64, 48);
    std::uniform_int_distribution<int> x(0, 60), y(0, 44), sz(4, 25);
    for (int k = 0; k < 4; ++k) {
      int i0 = x(rng), j0 = y(rng);
      img.Fill(i0, j0, std::min(63, i0 + sz(rng)), std::min(47, j0 + sz(rng)));
    }
    Image ref = ReferenceZhangSuen(img);
    if (ForegroundComponents(ref, img, false) != ForegroundComponents(img, img, false)) {
      continue;  // Plain Zhang-Suen broke topology here; the guard differs.
    }
    ++compared;
    Image s = Thin(img, false, /*cleanup=*/false);
    EXPECT_EQ(s.px, ref.px) << "trial " << trial << "\ninput\n"
                            << img.ToString() << "ours\n"
                            << s.ToString() << "reference\n"
                            << ref.ToString();
  }
  EXPECT_GE(compared, 30);
}

void CheckTopologyOnRandom(bool pinch, double density, int size, int trials, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution coin(density);
  for (int trial = 0; trial < trials; ++trial) {
    Image img(size, size * 3 / 4);
    // Noise plus a few free rooms, so both thin and thick parts occur.
    for (auto& v : img.px) v = coin(rng) ? 1 : 0;
    std::uniform_int_distribution<int> x(0, img.w - 1), y(0, img.h - 1), sz(2, size / 3);
    for (int k = 0; k < 3; ++k) {
      int i0 = x(rng), j0 = y(rng);
      img.Fill(i0, j0, std::min(img.w - 1, i0 + sz(rng)), std::min(img.h - 1, j0 + sz(rng)));
    }
    Image s = Thin(img, pinch);
    Checks c = Analyse(s, img, pinch);
    ASSERT_EQ(c.components, ForegroundComponents(img, img, pinch)) << "trial " << trial << "\n"
                                                                   << img.ToString() << "\n"
                                                                   << s.ToString();
    if (!pinch) {
      ASSERT_EQ(BackgroundComponents(s), BackgroundComponents(img)) << "trial " << trial << "\n"
                                                                    << img.ToString() << "\n"
                                                                    << s.ToString();
    }
    ASSERT_EQ(c.removable, 0) << "trial " << trial << "\n" << s.ToString();
    for (size_t k = 0; k < s.px.size(); ++k) {
      if (s.px[k]) {
        ASSERT_TRUE(img.px[k]) << "skeleton outside the foreground";
      }
    }
  }
}

TEST(ThinningTest, RandomRastersKeepTopology) {
  CheckTopologyOnRandom(false, 0.55, 48, 150, 1);
  CheckTopologyOnRandom(false, 0.75, 64, 100, 2);
  CheckTopologyOnRandom(false, 0.9, 96, 40, 3);
}

TEST(ThinningTest, RandomRastersKeepPinchAwareConnectivity) {
  CheckTopologyOnRandom(true, 0.55, 48, 150, 4);
  CheckTopologyOnRandom(true, 0.75, 64, 100, 5);
  CheckTopologyOnRandom(true, 0.9, 96, 40, 6);
}

TEST(ThinningTest, StopConditionIsHonoured) {
  Image img(200, 200);
  img.Fill(0, 0, 199, 199);
  StopCondition stop(absl::InfinitePast(), nullptr);
  EXPECT_FALSE(ThinZhangSuen(&img.px, img.w, img.h, nullptr, stop));
}

TEST(ThinningTest, StatsAreFilled) {
  Image img(100, 60);
  img.Fill(10, 10, 89, 49);
  ThinningStats st;
  ASSERT_TRUE(ThinZhangSuen(&img.px, img.w, img.h, &st));
  EXPECT_GE(st.iterations, 10);  // About half the 40-pixel thickness.
  EXPECT_GT(st.pixels_deleted, 0u);
  EXPECT_LT(st.pixels_visited, uint64_t{20} * 100 * 60);  // Near the pixel count.
}

}  // namespace
}  // namespace dpnav
