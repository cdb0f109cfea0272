// Direct tests of the PGM reader (core/io/internal/pgm): hand-made P5 and P2
// images, random images written by this test's own encoder (8 and 16 bit,
// every maxval edge, comments and any whitespace between the header tokens)
// read back pixel for pixel, the pixel limit at its boundary, and a table of
// malformed headers and truncated data (each row its own test).
#include "core/io/internal/pgm.h"

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/planning/map.h"
#include "gtest/gtest.h"
#include "testing/param_name.h"

namespace dpnav {
namespace {

using io_internal::ParsePgm;
using io_internal::PgmImage;

// A 3 x 2 P5 image: top row 0 (black, occupied) 255 (white, free) 205 (grey,
// unknown); bottom row 255 255 0.
std::string TinyP5() {
  std::string s = "P5\n# comment\n3 2\n255\n";
  for (int v : {0, 255, 205, 255, 255, 0}) s.push_back(static_cast<char>(v));
  return s;
}

TEST(Pgm, ReadsP5P2And16Bit) {
  auto a = ParsePgm(TinyP5(), kMaxGridCells);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(a->width, 3);
  EXPECT_EQ(a->height, 2);
  EXPECT_EQ(a->maxval, 255);
  EXPECT_EQ(a->pixels, (std::vector<uint16_t>{0, 255, 205, 255, 255, 0}));

  auto b = ParsePgm("P2\n# c\n3 2 # inline\n255\n0 255 205\n255 255 0\n", kMaxGridCells);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->pixels, a->pixels);

  std::string s16 = "P5 2 1 65535\n";
  for (int v : {0x12, 0x34, 0xff, 0xff}) s16.push_back(static_cast<char>(v));
  auto c = ParsePgm(s16, kMaxGridCells);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->maxval, 65535);
  EXPECT_EQ(c->pixels, (std::vector<uint16_t>{0x1234, 0xffff}));
}

// The test's own PGM writer: `sep` between the header tokens (it may hold
// comments), one whitespace byte before P5 data, big-endian 16-bit samples.
std::string Encode(bool binary, int width, int height, int maxval,
                   const std::vector<uint16_t>& pixels, const std::string& sep = "\n") {
  std::string s = absl::StrCat(binary ? "P5" : "P2", sep, width, sep, height, sep, maxval);
  if (binary) {
    s.push_back('\n');
    for (uint16_t v : pixels) {
      if (maxval >= 256) s.push_back(static_cast<char>(v >> 8));
      s.push_back(static_cast<char>(v & 0xff));
    }
  } else {
    for (size_t k = 0; k < pixels.size(); ++k) {
      absl::StrAppend(&s, k % static_cast<size_t>(width) == 0 ? "\n" : " ", pixels[k]);
    }
    s.push_back('\n');
  }
  return s;
}

TEST(Pgm, RandomImagesReadBackPixelForPixel) {
  std::mt19937_64 rng(7);
  const std::vector<std::string> seps = {
      " ", "\n", "\t", "\r\n", " # a comment\n", "\n#\n#another one\n  "};
  const std::vector<int> maxvals = {1, 2, 100, 254, 255, 256, 1000, 65534, 65535};
  int trial = 0;
  for (bool binary : {true, false}) {
    for (int maxval : maxvals) {
      for (const std::string& sep : seps) {
        std::uniform_int_distribution<int> size(1, 17), value(0, maxval);
        const int w = size(rng), h = size(rng);
        std::vector<uint16_t> pixels(static_cast<size_t>(w) * h);
        for (uint16_t& p : pixels) p = static_cast<uint16_t>(value(rng));
        // The extremes, and (8 bit) a first sample that is a whitespace byte.
        pixels.front() = maxval >= 10 ? 10 : 0;
        pixels.back() = static_cast<uint16_t>(maxval);
        const std::string bytes = Encode(binary, w, h, maxval, pixels, sep);
        SCOPED_TRACE(::testing::Message() << "trial " << trial++ << (binary ? " P5" : " P2")
                                          << " maxval " << maxval << " " << w << " x " << h);
        auto img = ParsePgm(bytes, kMaxGridCells);
        ASSERT_TRUE(img.ok()) << img.status();
        EXPECT_EQ(img->width, w);
        EXPECT_EQ(img->height, h);
        EXPECT_EQ(img->maxval, maxval);
        EXPECT_EQ(img->pixels, pixels);
        // Bytes after the raster are ignored.
        auto trailing = ParsePgm(bytes + "trailing bytes\n", kMaxGridCells);
        ASSERT_TRUE(trailing.ok()) << trailing.status();
        EXPECT_EQ(trailing->pixels, pixels);
        // One sample short: truncated.
        if (binary) {
          const size_t cut = maxval >= 256 ? 2 : 1;
          EXPECT_EQ(ParsePgm(bytes.substr(0, bytes.size() - cut), kMaxGridCells).status().code(),
                    absl::StatusCode::kInvalidArgument);
        }
      }
    }
  }
}

TEST(Pgm, PixelLimitIsCheckedAtItsBoundary) {
  const std::string bytes = Encode(true, 6, 5, 255, std::vector<uint16_t>(30, 7));
  EXPECT_TRUE(ParsePgm(bytes, 30).ok());
  EXPECT_EQ(ParsePgm(bytes, 29).status().code(), absl::StatusCode::kResourceExhausted);
}

struct BadPgm {
  std::string name;
  std::string input;
  absl::StatusCode code;
};

void PrintTo(const BadPgm& c, std::ostream* os) { *os << c.name; }

using C = absl::StatusCode;

class PgmRejects : public ::testing::TestWithParam<BadPgm> {};

TEST_P(PgmRejects, Malformed) {
  const BadPgm& c = GetParam();
  auto img = ParsePgm(c.input, kMaxGridCells);
  EXPECT_FALSE(img.ok()) << c.name;
  EXPECT_EQ(img.status().code(), c.code) << c.name << ": " << img.status();
}

INSTANTIATE_TEST_SUITE_P(
    Rows, PgmRejects,
    ::testing::ValuesIn(std::vector<BadPgm>{
        {"empty", "", C::kInvalidArgument},
        {"bad magic", "P6\n1 1\n255\n\x01\x02\x03", C::kInvalidArgument},
        {"PNG", "\x89PNG\r\n", C::kInvalidArgument},
        {"magic glued", "P55 1 1 255\n.", C::kInvalidArgument},
        {"no size", "P5\n", C::kInvalidArgument},
        {"zero width", "P5\n0 1\n255\n", C::kInvalidArgument},
        {"negative height", "P5\n1 -1\n255\n.", C::kInvalidArgument},
        {"maxval 0", "P5\n1 1\n0\n\x00", C::kInvalidArgument},
        {"maxval too big", "P5\n1 1\n65536\n\x00\x00", C::kInvalidArgument},
        {"truncated data", "P5\n4 4\n255\n\x01\x02\x03", C::kInvalidArgument},
        {"truncated 16-bit", "P5\n2 1\n1000\n\x01\x02\x03", C::kInvalidArgument},
        {"no byte after maxval", "P5\n1 1\n255", C::kInvalidArgument},
        {"value above maxval", std::string("P5\n1 1\n100\n\xc8", 12), C::kInvalidArgument},
        {"P2 value above maxval", "P2\n1 1\n100\n200\n", C::kInvalidArgument},
        {"P2 truncated", "P2\n3 1\n255\n1 2\n", C::kInvalidArgument},
        {"P2 garbage", "P2\n2 1\n255\n1 x\n", C::kInvalidArgument},
        {"1e9 x 1e9", "P5\n1000000000 1000000000\n255\n", C::kResourceExhausted},
        {"overflowing width", "P5\n99999999999999999999 1\n255\n", C::kInvalidArgument},
        // More header and data faults.
        {"magic only P", "P", C::kInvalidArgument},
        {"lower-case magic", "p5\n1 1\n255\n\x01", C::kInvalidArgument},
        {"no maxval", "P5\n2 2\n", C::kInvalidArgument},
        {"size glued to text", "P5\n2x 2\n255\n\x01\x01\x01\x01", C::kInvalidArgument},
        {"negative maxval", "P5\n1 1\n-1\n\x01", C::kInvalidArgument},
        {"maxval with a decimal point", "P5\n1 1\n255.0\n\x01", C::kInvalidArgument},
        {"comment hiding the height", "P5\n2 # 2\n255\n\x01\x01", C::kInvalidArgument},
        {"header with no data byte", "P5\n1 1\n255\n", C::kInvalidArgument},
        {"16-bit sample above maxval", std::string("P5\n1 1\n1000\n\x03\xe9", 14),
         C::kInvalidArgument},
        {"P2 value over 65535", "P2\n1 1\n65535\n70000\n", C::kInvalidArgument},
        {"P2 negative value", "P2\n2 1\n255\n1 -2\n", C::kInvalidArgument},
        {"P2 missing last value", "P2\n2 2\n255\n1 2 3\n", C::kInvalidArgument},
        {"wide but short 1e9 x 1", "P5\n1000000000 1\n255\n\x01", C::kResourceExhausted},
    }),
    [](const ::testing::TestParamInfo<BadPgm>& info) {
      return ::dpnav::testing::ParamTestName(info.param.name);
    });

}  // namespace
}  // namespace dpnav
