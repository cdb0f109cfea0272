// Tests of the map readers (core/io/map_io.h): hand-made inputs with known
// cells, malformed inputs of every kind, and every map in ../shared. The PGM
// reader itself is tested directly in pgm_test.cc.
#include "core/io/map_io.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/io/internal/pgm.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "testing/param_name.h"
#include "testing/test_support.h"

namespace dpnav {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char kTinyYaml[] =
    "image: tiny.pgm\nresolution: 0.5\norigin: [1.0, -2.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

// A 3 x 2 P5 image: top row 0 (black, occupied) 255 (white, free) 205 (grey,
// unknown); bottom row 255 255 0.
std::string TinyP5() {
  std::string s = "P5\n# comment\n3 2\n255\n";
  for (int v : {0, 255, 205, 255, 255, 0}) s.push_back(static_cast<char>(v));
  return s;
}

class TempDir {
 public:
  TempDir() {
    path_ =
        fs::temp_directory_path() / absl::StrCat("dpnav_map_io_test_", ::getpid(), "_", counter_++);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string Write(const std::string& rel, const std::string& content) const {
    const fs::path p = path_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p.string();
  }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

// ---- Rectangle-world JSON -------------------------------------------------

TEST(RectWorldJson, ParsesFieldsAndObstacles) {
  auto w = ParseRectWorldJson(
      R"({"name": "t", "width": 100, "height": 50.5,
          "obstacles": [{"min_x": 1, "min_y": 2, "max_x": 3, "max_y": 4},
                        {"min_x": 0, "min_y": 0, "max_x": 100, "max_y": 1}]})");
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->name, "t");
  EXPECT_EQ(w->width, 100);
  EXPECT_EQ(w->height, 50.5);
  ASSERT_EQ(w->obstacles.size(), 2u);
  EXPECT_EQ(w->obstacles[0].min, Vec2(1, 2));
  EXPECT_EQ(w->obstacles[0].max, Vec2(3, 4));
  EXPECT_EQ(w->obstacles[1].max, Vec2(100, 1));
}

TEST(RectWorldJson, RoundTripsExactly) {
  RectWorld w;
  w.name = "round";
  w.width = 13000;
  w.height = 0.1 + 0.2;  // Not a short decimal.
  w.obstacles.push_back(Box{Vec2(1.0 / 3, 2), Vec2(5768.7, 8992.0000000001)});
  auto back = ParseRectWorldJson(RectWorldToJson(w));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->name, w.name);
  EXPECT_EQ(back->height, w.height);
  ASSERT_EQ(back->obstacles.size(), 1u);
  EXPECT_EQ(back->obstacles[0].min, w.obstacles[0].min);
  EXPECT_EQ(back->obstacles[0].max, w.obstacles[0].max);
  EXPECT_THAT(RectWorldToJson(w), HasSubstr("\"min_x\""));
}

struct BadCase {
  const char* name;
  std::string input;
  absl::StatusCode code;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

using C = absl::StatusCode;

std::string RowName(const ::testing::TestParamInfo<BadCase>& info) {
  return testing::ParamTestName(info.param.name);
}

class RectWorldJsonRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(RectWorldJsonRejects, Malformed) {
  const BadCase& c = GetParam();
  auto w = ParseRectWorldJson(c.input);
  EXPECT_FALSE(w.ok()) << c.name;
  EXPECT_EQ(w.status().code(), c.code) << c.name << ": " << w.status();
  EXPECT_FALSE(w.status().message().empty()) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Rows, RectWorldJsonRejects,
    ::testing::ValuesIn(std::vector<BadCase>{
        {"empty", "", C::kInvalidArgument},
        {"not json", "hello", C::kInvalidArgument},
        {"truncated", R"({"width": 10, "height": )", C::kInvalidArgument},
        {"array", "[1, 2]", C::kInvalidArgument},
        {"unknown field", R"({"width": 10, "height": 10, "colour": 1})", C::kInvalidArgument},
        {"wrong type", R"({"width": "wide", "height": 10})", C::kInvalidArgument},
        {"zero size", R"({"width": 0, "height": 10})", C::kInvalidArgument},
        {"negative size", R"({"width": -5, "height": 10})", C::kInvalidArgument},
        {"missing height", R"({"width": 10})", C::kInvalidArgument},
        {"NaN width", R"({"width": "NaN", "height": 10})", C::kInvalidArgument},
        {"infinite height", R"({"width": 10, "height": "Infinity"})", C::kInvalidArgument},
        {"NaN obstacle",
         R"({"width": 10, "height": 10, "obstacles": [{"min_x": "NaN", "max_x": 1, "max_y": 1}]})",
         C::kInvalidArgument},
        {"inverted obstacle",
         R"({"width": 10, "height": 10, "obstacles": [{"min_x": 5, "max_x": 1, "max_y": 1}]})",
         C::kInvalidArgument},
        {"huge coordinate", R"({"width": 1e300, "height": 10})", C::kInvalidArgument},
    }),
    RowName);

TEST(RectWorldJson, RejectsTooManyObstacles) {
  std::string json = R"({"width": 10, "height": 10, "obstacles": [)";
  for (size_t k = 0; k <= kMaxObstacles; ++k) {
    if (k) json += ",";
    json += "{}";
  }
  json += "]}";
  auto w = ParseRectWorldJson(json);
  EXPECT_EQ(w.status().code(), absl::StatusCode::kResourceExhausted) << w.status();
}

TEST(RectWorldJson, RejectsOversizedInput) {
  std::string json(kMaxRectWorldJsonBytes + 1, ' ');
  EXPECT_EQ(ParseRectWorldJson(json).status().code(), absl::StatusCode::kResourceExhausted);
}

// ---- MovingAI ---------------------------------------------------------------

TEST(MovingAi, ParsesCellsWithRowsDown) {
  auto g = ParseMovingAiMap("type octile\nheight 2\nwidth 4\nmap\n.G@T\nS.W.\n", "m");
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->name, "m");
  EXPECT_EQ(g->width, 4);
  EXPECT_EQ(g->height, 2);
  EXPECT_EQ(g->resolution, 1.0);
  EXPECT_EQ(g->origin, Vec2(0, 0));
  // Row j is the file's row j: (2, 0) is '@', (2, 1) is 'W' (blocked too).
  const std::vector<uint8_t> expect = {0, 0, 1, 1, 0, 0, 1, 0};
  EXPECT_EQ(g->blocked, expect);
}

TEST(MovingAi, AcceptsCrlfWidthFirstAndTrailingBlankLines) {
  auto g = ParseMovingAiMap("type octile\r\nwidth 3\r\nheight 1\r\nmap\r\n.@.\r\n\r\n\n", "m");
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->width, 3);
  EXPECT_EQ(g->height, 1);
  EXPECT_EQ(g->blocked, (std::vector<uint8_t>{0, 1, 0}));
}

class MovingAiRejects : public ::testing::TestWithParam<BadCase> {};

TEST_P(MovingAiRejects, Malformed) {
  const BadCase& c = GetParam();
  auto g = ParseMovingAiMap(c.input, "bad");
  EXPECT_FALSE(g.ok()) << c.name;
  EXPECT_EQ(g.status().code(), c.code) << c.name << ": " << g.status();
}

INSTANTIATE_TEST_SUITE_P(
    Rows, MovingAiRejects,
    ::testing::ValuesIn(std::vector<BadCase>{
        {"empty", "", C::kInvalidArgument},
        {"no type", "height 1\nwidth 1\nmap\n.\n", C::kInvalidArgument},
        {"bad type", "type hex\nheight 1\nwidth 1\nmap\n.\n", C::kInvalidArgument},
        {"no map line", "type octile\nheight 1\nwidth 1\n.\n", C::kInvalidArgument},
        {"unknown key", "type octile\ndepth 1\nheight 1\nwidth 1\nmap\n.\n", C::kInvalidArgument},
        {"duplicate key", "type octile\nheight 1\nheight 1\nwidth 1\nmap\n.\n",
         C::kInvalidArgument},
        {"missing width", "type octile\nheight 1\nmap\n.\n", C::kInvalidArgument},
        {"zero height", "type octile\nheight 0\nwidth 1\nmap\n", C::kInvalidArgument},
        {"negative width", "type octile\nheight 1\nwidth -3\nmap\n...\n", C::kInvalidArgument},
        {"non-integer", "type octile\nheight 1.5\nwidth 1\nmap\n.\n", C::kInvalidArgument},
        {"overflowing integer", "type octile\nheight 99999999999999999999999\nwidth 1\nmap\n",
         C::kInvalidArgument},
        {"short row", "type octile\nheight 2\nwidth 3\nmap\n...\n..\n", C::kInvalidArgument},
        {"long row", "type octile\nheight 2\nwidth 3\nmap\n...\n....\n", C::kInvalidArgument},
        {"missing rows", "type octile\nheight 3\nwidth 3\nmap\n...\n...\n", C::kInvalidArgument},
        {"extra rows", "type octile\nheight 1\nwidth 3\nmap\n...\n...\n", C::kInvalidArgument},
        {"1e9 x 1e9", "type octile\nheight 1000000000\nwidth 1000000000\nmap\n",
         C::kResourceExhausted},
        {"product over limit", "type octile\nheight 65536\nwidth 65536\nmap\n",
         C::kResourceExhausted},
    }),
    RowName);

TEST(MovingAi, HugeHeaderWithTinyBodyIsRejectedBeforeAllocating) {
  // Within the cell limit but far more cells than bytes: refused up front
  // rather than allocating 64M cells.
  auto g = ParseMovingAiMap("type octile\nheight 8192\nwidth 8192\nmap\n..\n", "bad");
  EXPECT_EQ(g.status().code(), absl::StatusCode::kInvalidArgument) << g.status();
  EXPECT_THAT(g.status().message(), HasSubstr("truncated"));
}

// ---- ROS ------------------------------------------------------------------------

TEST(RosMap, TrinaryCellsFlipRowsAndUseYamlFrame) {
  auto g = ParseRosMap(kTinyYaml, TinyP5(), {}, "tiny");
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->width, 3);
  EXPECT_EQ(g->height, 2);
  EXPECT_EQ(g->resolution, 0.5);
  EXPECT_EQ(g->origin, Vec2(1.0, -2.0));
  // Grid row 0 (lowest y) is the image's bottom row: free free occupied.
  // Grid row 1 is the top row: occupied free unknown(blocked).
  EXPECT_EQ(g->blocked, (std::vector<uint8_t>{0, 0, 1, 1, 0, 1}));

  MapReadOptions opts;
  opts.unknown_is_free = true;
  auto u = ParseRosMap(kTinyYaml, TinyP5(), opts, "tiny");
  ASSERT_TRUE(u.ok()) << u.status();
  EXPECT_EQ(u->blocked, (std::vector<uint8_t>{0, 0, 1, 1, 0, 0}));
}

TEST(RosMap, NegateScaleRawAnd16Bit) {
  const std::string base = "image: a.pgm\nresolution: 1\norigin: [0, 0, 0]\n";
  // negate: white (255) is occupied, black free, grey 205 -> p = 0.80 occupied.
  auto n = ParseRosMap(base + "negate: 1\n", TinyP5(), {}, "n");
  ASSERT_TRUE(n.ok()) << n.status();
  EXPECT_EQ(n->blocked, (std::vector<uint8_t>{1, 1, 0, 0, 1, 1}));
  // negate as a bool.
  auto nb = ParseRosMap(base + "negate: true\n", TinyP5(), {}, "n");
  ASSERT_TRUE(nb.ok()) << nb.status();
  EXPECT_EQ(nb->blocked, n->blocked);

  // scale: the grey cell (graded occupancy) is blocked even with unknown_is_free.
  MapReadOptions free_unknown;
  free_unknown.unknown_is_free = true;
  auto s = ParseRosMap(base + "mode: scale\n", TinyP5(), free_unknown, "s");
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->blocked, (std::vector<uint8_t>{0, 0, 1, 1, 0, 1}));

  // raw: 0 free, 1..100 occupied, above 100 unknown.
  std::string raw = "P2 4 1 255\n0 1 100 255\n";
  auto r = ParseRosMap(base + "mode: raw\n", raw, {}, "r");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->blocked, (std::vector<uint8_t>{0, 1, 1, 1}));
  auto ru = ParseRosMap(base + "mode: raw\n", raw, free_unknown, "r");
  ASSERT_TRUE(ru.ok()) << ru.status();
  EXPECT_EQ(ru->blocked, (std::vector<uint8_t>{0, 1, 1, 0}));

  // 16 bit: p = (65535 - v) / 65535 with the default thresholds.
  std::string s16 = "P5 3 1 65535\n";
  for (int v : {0, 0, 0xff, 0xff, 0x80, 0x00}) s16.push_back(static_cast<char>(v));
  auto w = ParseRosMap(base, s16, {}, "w");
  ASSERT_TRUE(w.ok()) << w.status();
  EXPECT_EQ(w->blocked, (std::vector<uint8_t>{1, 0, 1}));  // 0.5 is unknown.
}

class RosMapRejectsYaml : public ::testing::TestWithParam<BadCase> {};

TEST_P(RosMapRejectsYaml, Malformed) {
  const BadCase& c = GetParam();
  const std::string pgm = TinyP5();
  auto g = ParseRosMap(c.input, pgm, {}, "bad");
  EXPECT_FALSE(g.ok()) << c.name;
  EXPECT_EQ(g.status().code(), c.code) << c.name << ": " << g.status();
}

INSTANTIATE_TEST_SUITE_P(
    Rows, RosMapRejectsYaml,
    ::testing::ValuesIn(std::vector<BadCase>{
        {"empty", "", C::kInvalidArgument},
        {"not a mapping", "- 1\n- 2\n", C::kInvalidArgument},
        {"syntax error", "image: [unclosed\n", C::kInvalidArgument},
        {"missing image", "resolution: 1\norigin: [0, 0, 0]\n", C::kInvalidArgument},
        {"empty image", "image: ''\nresolution: 1\norigin: [0, 0, 0]\n", C::kInvalidArgument},
        {"image list", "image: [a]\nresolution: 1\norigin: [0, 0, 0]\n", C::kInvalidArgument},
        {"missing resolution", "image: a.pgm\norigin: [0, 0, 0]\n", C::kInvalidArgument},
        {"zero resolution", "image: a.pgm\nresolution: 0\norigin: [0, 0, 0]\n",
         C::kInvalidArgument},
        {"negative resolution", "image: a.pgm\nresolution: -0.05\norigin: [0, 0, 0]\n",
         C::kInvalidArgument},
        {"NaN resolution", "image: a.pgm\nresolution: .nan\norigin: [0, 0, 0]\n",
         C::kInvalidArgument},
        {"text resolution", "image: a.pgm\nresolution: fine\norigin: [0, 0, 0]\n",
         C::kInvalidArgument},
        {"missing origin", "image: a.pgm\nresolution: 1\n", C::kInvalidArgument},
        {"short origin", "image: a.pgm\nresolution: 1\norigin: [0]\n", C::kInvalidArgument},
        {"infinite origin", "image: a.pgm\nresolution: 1\norigin: [.inf, 0, 0]\n",
         C::kInvalidArgument},
        {"rotated origin", "image: a.pgm\nresolution: 1\norigin: [0, 0, 0.5]\n",
         C::kInvalidArgument},
        {"unknown mode", "image: a.pgm\nresolution: 1\norigin: [0, 0, 0]\nmode: fuzzy\n",
         C::kInvalidArgument},
        {"bad negate", "image: a.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 2\n",
         C::kInvalidArgument},
        {"inverted thresholds",
         "image: a.pgm\nresolution: 1\norigin: [0, 0, 0]\nfree_thresh: 0.9\noccupied_thresh: 0.1\n",
         C::kInvalidArgument},
        {"threshold above 1",
         "image: a.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 2\n",
         C::kInvalidArgument},
        {"huge extent", "image: a.pgm\nresolution: 1e300\norigin: [0, 0, 0]\n",
         C::kInvalidArgument},
    }),
    RowName);

TEST(RosMap, RejectsBadImage) {
  EXPECT_EQ(ParseRosMap(kTinyYaml, "P5\n3 2\n255\n\x01", {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseRosMap(kTinyYaml, "P5\n1000000000 1000000000\n255\n", {}, "t").status().code(),
            absl::StatusCode::kResourceExhausted);
  auto g = ParseRosMap(kTinyYaml, "P6\n1 1\n255\nabc", {}, "t");
  EXPECT_THAT(g.status().message(), HasSubstr("tiny.pgm"));
}

TEST(RosMap, DeeplyNestedYamlDoesNotCrash) {
  std::string yaml = "image: " + std::string(100000, '[') + "\n";
  EXPECT_EQ(ParseRosMap(yaml, TinyP5(), {}, "t").status().code(),
            absl::StatusCode::kInvalidArgument);
}

// ---- DecodeMap / ReadMapFile -------------------------------------------------------

TEST(DecodeMap, EachFormat) {
  auto j = DecodeMap(MapFormat::kRectWorldJson, R"({"name": "in", "width": 2, "height": 3})", "",
                     {}, "given");
  ASSERT_TRUE(j.ok()) << j.status();
  EXPECT_EQ(MapName(*j), "given");
  auto j2 = DecodeMap(MapFormat::kRectWorldJson, R"({"name": "in", "width": 2, "height": 3})", "",
                      {}, "");
  ASSERT_TRUE(j2.ok()) << j2.status();
  EXPECT_EQ(MapName(*j2), "in");

  auto m =
      DecodeMap(MapFormat::kMovingAi, "type octile\nheight 1\nwidth 2\nmap\n.@\n", "", {}, "m");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_TRUE(std::holds_alternative<OccupancyGrid>(*m));

  // The YAML's image path is not opened: the bytes are used, whatever it says.
  auto r = DecodeMap(MapFormat::kRosYaml, "image: /etc/passwd\nresolution: 1\norigin: [0, 0, 0]\n",
                     TinyP5(), {}, "r");
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(std::get<OccupancyGrid>(*r).width, 3);

  EXPECT_EQ(DecodeMap(MapFormat::kRosYaml, kTinyYaml, "", {}, "r").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      DecodeMap(MapFormat::kMovingAi, "type octile\nheight 1\nwidth 1\nmap\n.\n", "x", {}, "m")
          .status()
          .code(),
      absl::StatusCode::kInvalidArgument);
}

TEST(ReadMapFile, ReadsEachFormatByExtensionWithStemAsName) {
  TempDir dir;
  const std::string json =
      dir.Write("w1.json", R"({"name": "inner", "width": 10, "height": 5, "obstacles": []})");
  const std::string map = dir.Write("g1.map", "type octile\nheight 1\nwidth 2\nmap\n.@\n");
  dir.Write("sub/tiny.pgm", TinyP5());
  const std::string yaml = dir.Write("sub/r1.yaml", kTinyYaml);
  const std::string yml = dir.Write("sub/r2.YML", kTinyYaml);

  auto a = ReadMapFile(json);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_EQ(MapName(*a), "w1");
  auto b = ReadMapFile(map);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(MapName(*b), "g1");
  auto c = ReadMapFile(yaml);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(MapName(*c), "r1");
  EXPECT_EQ(std::get<OccupancyGrid>(*c).blocked, (std::vector<uint8_t>{0, 0, 1, 1, 0, 1}));
  EXPECT_TRUE(ReadMapFile(yml).ok());
}

TEST(ReadMapFile, Errors) {
  TempDir dir;
  EXPECT_EQ(ReadMapFile((dir.path() / "none.map").string()).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(ReadMapFile(dir.Write("x.png", "x")).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadMapFile(dir.path().string() + "/").status().code(),
            absl::StatusCode::kInvalidArgument);
  fs::create_directories(dir.path() / "d.map");
  EXPECT_EQ(ReadMapFile((dir.path() / "d.map").string()).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto bad = ReadMapFile(dir.Write("bad.map", "type octile\nheight 1\n"));
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("bad.map"));

  // Image missing on disk.
  EXPECT_EQ(ReadMapFile(dir.Write("nopgm.yaml", kTinyYaml)).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(ReadMapFile, ImagePathMustStayInTheYamlFolder) {
  TempDir dir;
  dir.Write("outside.pgm", TinyP5());
  dir.Write("maps/ok/inner.pgm", TinyP5());
  const std::string rest = "\nresolution: 1\norigin: [0, 0, 0]\n";
  const std::string escape = dir.Write("maps/escape.yaml", "image: ../outside.pgm" + rest);
  const std::string sneaky = dir.Write("maps/sneaky.yaml", "image: ok/../../outside.pgm" + rest);
  const std::string absolute =
      dir.Write("maps/abs.yaml", "image: " + (dir.path() / "outside.pgm").string() + rest);
  const std::string inner = dir.Write("maps/inner.yaml", "image: ok/./inner.pgm" + rest);
  const std::string dot = dir.Write("maps/dot.yaml", "image: ." + rest);

  for (const std::string& p : {escape, sneaky, absolute, dot}) {
    auto g = ReadMapFile(p);
    EXPECT_EQ(g.status().code(), absl::StatusCode::kPermissionDenied) << p << ": " << g.status();
  }
  EXPECT_TRUE(ReadMapFile(inner).ok());
  MapReadOptions trusted;
  trusted.allow_any_image_path = true;
  EXPECT_TRUE(ReadMapFile(escape, trusted).ok());
  EXPECT_TRUE(ReadMapFile(absolute, trusted).ok());
}

TEST(ReadFileWithLimit, RefusesLargeFilesBeforeReading) {
  TempDir dir;
  const std::string p = dir.Write("big.map", std::string(1000, '.'));
  EXPECT_EQ(ReadFileWithLimit(p, 999).status().code(), absl::StatusCode::kResourceExhausted);
  auto ok = ReadFileWithLimit(p, 1000);
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->size(), 1000u);
}

TEST(MapFormat, FromPath) {
  EXPECT_EQ(*MapFormatFromPath("a/b.JSON"), MapFormat::kRectWorldJson);
  EXPECT_EQ(*MapFormatFromPath("x.map"), MapFormat::kMovingAi);
  EXPECT_EQ(*MapFormatFromPath("x.yml"), MapFormat::kRosYaml);
  EXPECT_FALSE(MapFormatFromPath("x").ok());
  EXPECT_FALSE(MapFormatFromPath("x.pgm").ok());
}

// ---- Mutated inputs -------------------------------------------------------------

// Random byte edits of valid inputs: every parser returns a value or an error
// (run under ASan/UBSan to catch out-of-bounds reads); a result that parses
// is always a valid map.
TEST(MutatedInputs, ParsersNeverCrashAndOnlyReturnValidMaps) {
  std::mt19937 rng(20260);
  const std::string json =
      R"({"name": "t", "width": 100, "height": 50, "obstacles": [{"min_x": 1, "min_y": 2,)"
      R"( "max_x": 3, "max_y": 4}]})";
  const std::string map = "type octile\nheight 3\nwidth 4\nmap\n.@..\n..T.\nS..G\n";
  const std::string p5 = TinyP5();
  const std::string p2 = "P2\n3 2\n255\n0 255 205\n255 255 0\n";
  const std::string yaml = kTinyYaml;
  auto mutate = [&](std::string s) {
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t pos = s.empty() ? 0 : rng() % s.size();
      switch (rng() % 4) {
        case 0:
          if (!s.empty()) s[pos] = static_cast<char>(rng());
          break;
        case 1:
          s.insert(s.begin() + pos, static_cast<char>("0123456789 \n-.e#[]{}\"P"[rng() % 22]));
          break;
        case 2:
          if (!s.empty()) s.erase(pos, 1 + rng() % 3);
          break;
        case 3:
          s.resize(pos);  // Truncate.
          break;
      }
    }
    return s;
  };
  int parsed = 0;
  for (int it = 0; it < 3000; ++it) {
    auto w = ParseRectWorldJson(mutate(json));
    if (w.ok()) {
      ++parsed;
      EXPECT_TRUE(ValidateMap(Map(*w)).ok());
    }
    auto g = ParseMovingAiMap(mutate(map), "m");
    if (g.ok()) {
      ++parsed;
      EXPECT_TRUE(ValidateMap(Map(*g)).ok());
    }
    for (const std::string* pgm : {&p5, &p2}) {
      auto r = ParseRosMap(it % 2 ? mutate(yaml) : yaml, mutate(*pgm), {}, "r");
      if (r.ok()) {
        ++parsed;
        EXPECT_TRUE(ValidateMap(Map(*r)).ok());
      }
    }
  }
  // Some mutations keep the input valid; most do not.
  EXPECT_GT(parsed, 0);
  EXPECT_LT(parsed, 4 * 3000);
}

// ---- Every shared map --------------------------------------------------------------

// Reads the dimensions from a MovingAI header or a PGM header independently.
std::pair<int, int> HeaderSize(const std::string& path) {
  std::ifstream in(path);
  std::string tok;
  int w = -1, h = -1;
  if (path.size() > 4 && path.substr(path.size() - 4) == ".pgm") {
    std::string line;
    std::getline(in, line);
    while (in.peek() == '#') std::getline(in, line);
    in >> w >> h;
    return {w, h};
  }
  while (in >> tok && tok != "map") {
    if (tok == "width") in >> w;
    if (tok == "height") in >> h;
  }
  return {w, h};
}

TEST(SharedMaps, EveryMovingAiMapParses) {
  DPNAV_REQUIRE_SHARED(shared);
  int count = 0;
  for (const auto& e : fs::directory_iterator(fs::path(shared) / "maps/movingai")) {
    if (e.path().extension() != ".map") continue;
    auto m = ReadMapFile(e.path().string());
    ASSERT_TRUE(m.ok()) << e.path() << ": " << m.status();
    const auto& g = std::get<OccupancyGrid>(*m);
    const auto [w, h] = HeaderSize(e.path().string());
    EXPECT_EQ(g.width, w) << e.path();
    EXPECT_EQ(g.height, h) << e.path();
    EXPECT_EQ(g.name, e.path().stem().string());
    size_t free = 0;
    for (uint8_t b : g.blocked) free += b == 0;
    EXPECT_GT(free, 0u) << e.path();
    ++count;
  }
  EXPECT_GE(count, 14);
}

TEST(SharedMaps, KnownMovingAiSizes) {
  DPNAV_REQUIRE_SHARED(shared);
  const struct {
    const char* file;
    int w, h;
  } known[] = {{"den520d.map", 256, 257},        {"AR0011SR.map", 512, 512},
               {"TheFrozenSea.map", 1024, 1024}, {"maze-128-128-2.map", 128, 128},
               {"orz900d.map", 1491, 656},       {"brc202d.map", 530, 481}};
  for (const auto& k : known) {
    auto m = ReadMapFile((fs::path(shared) / "maps/movingai" / k.file).string());
    ASSERT_TRUE(m.ok()) << k.file << ": " << m.status();
    EXPECT_EQ(std::get<OccupancyGrid>(*m).width, k.w) << k.file;
    EXPECT_EQ(std::get<OccupancyGrid>(*m).height, k.h) << k.file;
  }
}

TEST(SharedMaps, EveryRosMapParses) {
  DPNAV_REQUIRE_SHARED(shared);
  const struct {
    const char* yaml;
    int w, h;
    double res;
    Vec2 origin;
  } known[] = {{"warehouse.yaml", 1006, 1674, 0.03, Vec2(-15.1, -25)},
               {"depot.yaml", 604, 307, 0.05, Vec2(0, 0)},
               {"willow-2010-02-18-0.10.yaml", 566, 608, 0.1, Vec2(0, 0)},
               {"aws_small_warehouse_002/map.yaml", 1536, 1504, 0.02, Vec2(-10, -20.24)}};
  for (const auto& k : known) {
    const fs::path p = fs::path(shared) / "maps/ros" / k.yaml;
    if (!fs::exists(p)) continue;
    for (bool unknown_free : {false, true}) {
      MapReadOptions opts;
      opts.unknown_is_free = unknown_free;
      auto m = ReadMapFile(p.string(), opts);
      ASSERT_TRUE(m.ok()) << k.yaml << ": " << m.status();
      const auto& g = std::get<OccupancyGrid>(*m);
      EXPECT_EQ(g.width, k.w) << k.yaml;
      EXPECT_EQ(g.height, k.h) << k.yaml;
      EXPECT_DOUBLE_EQ(g.resolution, k.res) << k.yaml;
      EXPECT_DOUBLE_EQ(g.origin.x(), k.origin.x()) << k.yaml;
      EXPECT_DOUBLE_EQ(g.origin.y(), k.origin.y()) << k.yaml;
      const auto [pw, ph] = HeaderSize((p.parent_path() / (p.stem().string() + ".pgm")).string());
      EXPECT_EQ(pw, k.w);
      EXPECT_EQ(ph, k.h);
    }
  }
}

TEST(SharedMaps, RosRowsAreFlipped) {
  // The image's top row must become the grid's highest row: compare with the
  // raw pixels decoded independently of the YAML reader.
  DPNAV_REQUIRE_SHARED(shared);
  const fs::path yaml = fs::path(shared) / "maps/ros/depot.yaml";
  auto m = ReadMapFile(yaml.string());
  ASSERT_TRUE(m.ok()) << m.status();
  const auto& g = std::get<OccupancyGrid>(*m);
  auto bytes = ReadFileWithLimit((fs::path(shared) / "maps/ros/depot.pgm").string());
  ASSERT_TRUE(bytes.ok());
  auto img = io_internal::ParsePgm(*bytes, kMaxGridCells);
  ASSERT_TRUE(img.ok());
  size_t mismatches = 0;
  for (int r = 0; r < img->height; ++r) {
    for (int i = 0; i < img->width; ++i) {
      const double p = (255.0 - img->pixels[static_cast<size_t>(r) * img->width + i]) / 255.0;
      const bool free = p < 0.25;  // depot's free_thresh; unknown is blocked.
      mismatches += g.Blocked(i, img->height - 1 - r) == free;
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(SharedMaps, EveryPaperWorldParses) {
  DPNAV_REQUIRE_SHARED(shared);
  int count = 0;
  for (const auto& e : fs::directory_iterator(fs::path(shared) / "worlds/paper")) {
    if (e.path().extension() != ".json") continue;
    auto m = ReadMapFile(e.path().string());
    ASSERT_TRUE(m.ok()) << e.path() << ": " << m.status();
    const auto& w = std::get<RectWorld>(*m);
    EXPECT_EQ(w.width, 13000);
    EXPECT_EQ(w.height, 10000);
    // rect-NNN-s2026: NNN obstacles.
    const int n = std::stoi(e.path().stem().string().substr(5, 3));
    EXPECT_EQ(w.obstacles.size(), static_cast<size_t>(n)) << e.path();
    // Round trip through the writer.
    auto back = ParseRectWorldJson(RectWorldToJson(w));
    ASSERT_TRUE(back.ok()) << back.status();
    ASSERT_EQ(back->obstacles.size(), w.obstacles.size());
    for (size_t k = 0; k < w.obstacles.size(); ++k) {
      EXPECT_EQ(back->obstacles[k].min, w.obstacles[k].min);
      EXPECT_EQ(back->obstacles[k].max, w.obstacles[k].max);
    }
    ++count;
  }
  EXPECT_EQ(count, 10);
}

}  // namespace
}  // namespace dpnav
