// Tests of the SVG renderer: every picture is parsed with a real XML parser
// (expat) and its elements checked against the input.
#include "core/render/render.h"

#include <expat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/planning/collision.h"
#include "core/planning/dp_refiner.h"
#include "core/planning/prepared_map.h"
#include "core/planning/thinning.h"
#include "core/render/internal/render_cells.h"
#include "core/render/render_plan.h"
#include "core/render/render_png.h"
#include "core/render/render_thinning.h"
#include "gtest/gtest.h"

namespace dpnav {
namespace {

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;  // Character data directly inside.
  int parent = -1;
};

struct Document {
  bool ok = false;
  std::string error;
  std::vector<Element> elements;

  std::vector<const Element*> WithClass(const std::string& cls) const {
    std::vector<const Element*> out;
    for (const Element& e : elements) {
      auto it = e.attrs.find("class");
      if (it != e.attrs.end() && it->second == cls) out.push_back(&e);
    }
    return out;
  }
  std::vector<const Element*> Named(const std::string& name) const {
    std::vector<const Element*> out;
    for (const Element& e : elements) {
      if (e.name == name) out.push_back(&e);
    }
    return out;
  }
  // Text of every <text> element, in order.
  std::vector<std::string> Texts() const {
    std::vector<std::string> out;
    for (const Element* e : Named("text")) out.push_back(e->text);
    return out;
  }
};

struct ParseState {
  Document* doc;
  std::vector<int> stack;
};

Document ParseXml(const std::string& xml) {
  Document doc;
  ParseState state{&doc, {}};
  std::unique_ptr<XML_ParserStruct, void (*)(XML_Parser)> parser(XML_ParserCreate("UTF-8"),
                                                                 XML_ParserFree);
  XML_SetUserData(parser.get(), &state);
  XML_SetElementHandler(
      parser.get(),
      [](void* data, const XML_Char* name, const XML_Char** atts) {
        auto* s = static_cast<ParseState*>(data);
        Element e;
        e.name = name;
        for (int k = 0; atts[k] != nullptr; k += 2) e.attrs[atts[k]] = atts[k + 1];
        e.parent = s->stack.empty() ? -1 : s->stack.back();
        s->doc->elements.push_back(std::move(e));
        s->stack.push_back(static_cast<int>(s->doc->elements.size()) - 1);
      },
      [](void* data, const XML_Char*) { static_cast<ParseState*>(data)->stack.pop_back(); });
  XML_SetCharacterDataHandler(parser.get(), [](void* data, const XML_Char* text, int len) {
    auto* s = static_cast<ParseState*>(data);
    if (!s->stack.empty()) s->doc->elements[s->stack.back()].text.append(text, len);
  });
  if (XML_Parse(parser.get(), xml.data(), static_cast<int>(xml.size()), XML_TRUE) ==
      XML_STATUS_ERROR) {
    doc.error =
        absl::StrFormat("line %d: %s", static_cast<int>(XML_GetCurrentLineNumber(parser.get())),
                        XML_ErrorString(XML_GetErrorCode(parser.get())));
    return doc;
  }
  doc.ok = true;
  return doc;
}

Document RenderAndParse(const RenderInput& input, const RenderOptions& options = {}) {
  absl::StatusOr<std::string> svg = RenderSvg(input, options);
  EXPECT_TRUE(svg.ok()) << svg.status();
  if (!svg.ok()) return {};
  Document doc = ParseXml(*svg);
  EXPECT_TRUE(doc.ok) << doc.error;
  if (!doc.ok) return doc;
  EXPECT_EQ(doc.elements.front().name, "svg");
  return doc;
}

RectWorld SmallWorld() {
  RectWorld w;
  w.name = "small";
  w.width = 100;
  w.height = 50;
  w.obstacles = {Box{Vec2(10, 10), Vec2(20, 40)}, Box{Vec2(40, 0), Vec2(50, 30)},
                 Box{Vec2(70, 20), Vec2(90, 30)}};
  return w;
}

std::vector<Vec2> ParsePoints(const std::string& points) {
  std::vector<Vec2> out;
  for (absl::string_view pair : absl::StrSplit(points, ' ', absl::SkipEmpty())) {
    std::vector<std::string> xy = absl::StrSplit(pair, ',');
    EXPECT_EQ(xy.size(), 2u) << pair;
    if (xy.size() == 2) out.emplace_back(std::stod(xy[0]), std::stod(xy[1]));
  }
  return out;
}

bool AnyTextContains(const Document& doc, const std::string& needle) {
  for (const std::string& t : doc.Texts()) {
    if (t.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(RenderSvgTest, RectWorldHasOneRectPerObstacleAndOnePolylinePerPath) {
  Map map = SmallWorld();
  RenderInput input;
  input.map = &map;
  const Polyline initial = {Vec2(5, 5), Vec2(30, 45), Vec2(60, 45), Vec2(95, 5)};
  const Polyline final_path = {Vec2(5, 5), Vec2(20, 40), Vec2(50, 30), Vec2(95, 5)};
  input.paths = {{"skeleton", initial, "", true}, {"dp_plus", final_path, "", false}};
  input.start = initial.front();
  input.goal = initial.back();
  RenderOptions options;
  options.units = "mm";
  Document doc = RenderAndParse(input, options);
  ASSERT_TRUE(doc.ok);

  EXPECT_EQ(doc.WithClass("obstacle").size(), SmallWorld().obstacles.size());
  std::vector<const Element*> paths = doc.WithClass("path");
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0]->attrs.at("data-label"), "skeleton");
  EXPECT_EQ(paths[1]->attrs.at("data-label"), "dp_plus");
  EXPECT_EQ(ParsePoints(paths[0]->attrs.at("points")).size(), initial.size());
  EXPECT_EQ(ParsePoints(paths[1]->attrs.at("points")).size(), final_path.size());
  EXPECT_EQ(doc.WithClass("start").size(), 1u);
  EXPECT_EQ(doc.WithClass("goal").size(), 1u);
  EXPECT_TRUE(
      AnyTextContains(doc, absl::StrFormat("skeleton: length %.2f mm", PathLength(initial))));
  EXPECT_TRUE(
      AnyTextContains(doc, absl::StrFormat("dp_plus: length %.2f mm", PathLength(final_path))));
  EXPECT_EQ(doc.WithClass("title").size(), 1u);
  EXPECT_EQ(doc.WithClass("title")[0]->text, "small");
}

TEST(RenderSvgTest, GeometryFollowsTheYAxis) {
  Map map = SmallWorld();
  RenderInput input;
  input.map = &map;
  input.paths = {{"p", {Vec2(0, 0), Vec2(100, 50)}, "", false}};
  RenderOptions options;
  options.size_px = 200;  // 2 px per world unit.
  for (YAxis axis : {YAxis::kUp, YAxis::kDown}) {
    options.y_axis = axis;
    Document doc = RenderAndParse(input, options);
    ASSERT_TRUE(doc.ok);
    const std::vector<Vec2> pts = ParsePoints(doc.WithClass("path")[0]->attrs.at("points"));
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_DOUBLE_EQ(pts[1].x() - pts[0].x(), 200);
    // World y up: the second point (higher y) is drawn above the first.
    EXPECT_DOUBLE_EQ(pts[1].y() - pts[0].y(), axis == YAxis::kUp ? -100 : 100);
    // Obstacle 1 spans x 40..50, y 0..30: 20 px wide, 60 px tall, touching the
    // bottom of the map area (kUp) or its top (kDown).
    const Element* r = doc.WithClass("obstacle")[1];
    EXPECT_DOUBLE_EQ(std::stod(r->attrs.at("width")), 20);
    EXPECT_DOUBLE_EQ(std::stod(r->attrs.at("height")), 60);
    const Element* area = doc.WithClass("map-area")[0];
    const double top = std::stod(area->attrs.at("y"));
    const double y = std::stod(r->attrs.at("y"));
    EXPECT_DOUBLE_EQ(y, axis == YAxis::kUp ? top + 100 - 60 : top);
  }
}

TEST(RenderSvgTest, EscapesTextAndSurvivesBadBytes) {
  RectWorld w = SmallWorld();
  w.name = "a<b>&\"c\" 'd' \x01 \xff\xfe caf\xc3\xa9";
  Map map = w;
  RenderInput input;
  input.map = &map;
  input.paths = {{"<dp&>", {Vec2(1, 1), Vec2(2, 2)}, "", false}};
  input.notes = {"note </text><script>"};
  Document doc = RenderAndParse(input);
  ASSERT_TRUE(doc.ok);
  const std::string expected = "a<b>&\"c\" 'd'  ?? caf\xc3\xa9";
  EXPECT_EQ(doc.WithClass("title")[0]->text, expected);
  EXPECT_EQ(doc.Named("title")[0]->text, expected);
  EXPECT_EQ(doc.WithClass("path")[0]->attrs.at("data-label"), "<dp&>");
  EXPECT_TRUE(AnyTextContains(doc, "note </text><script>"));
  EXPECT_TRUE(doc.Named("script").empty());
}

TEST(XmlEscapeTest, EscapesMarkupAndKeepsValidUtf8) {
  EXPECT_EQ(XmlEscape("<&>\"'"), "&lt;&amp;&gt;&quot;&apos;");
  EXPECT_EQ(XmlEscape("\xe2\x82\xac"), "\xe2\x82\xac");  // Euro sign.
  EXPECT_EQ(XmlEscape("\xc0\xaf"), "??");                // Overlong '/'.
  EXPECT_EQ(XmlEscape("\xed\xa0\x80"), "???");           // A UTF-16 surrogate.
  EXPECT_EQ(XmlEscape("\xf0\x9f\x98"), "???");           // Truncated.
  EXPECT_EQ(XmlEscape("a\x7f\x1b"
                      "b\tc"),
            "ab\tc");
}

OccupancyGrid GridFromRows(const std::vector<std::string>& rows) {
  OccupancyGrid g;
  g.name = "grid";
  g.height = static_cast<int>(rows.size());
  g.width = static_cast<int>(rows[0].size());
  g.blocked.resize(static_cast<size_t>(g.width) * g.height);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) g.blocked[j * g.width + i] = rows[j][i] == '#';
  }
  return g;
}

// The cells covered by a path of "M i j h w v h h-w z" rectangles.
std::set<std::pair<int, int>> CellsOfPath(const std::string& d) {
  std::set<std::pair<int, int>> cells;
  std::string s = d;
  for (char& c : s) {
    if (c == 'M' || c == 'h' || c == 'v' || c == 'z') c = ' ';
  }
  std::istringstream in(s);
  int i, j, w, h, neg_w;
  while (in >> i >> j >> w >> h >> neg_w) {
    EXPECT_EQ(neg_w, -w);
    for (int a = i; a < i + w; ++a) {
      for (int b = j; b < j + h; ++b) {
        EXPECT_TRUE(cells.insert({a, b}).second) << "cell drawn twice: " << a << "," << b;
      }
    }
  }
  return cells;
}

TEST(RenderSvgTest, GridCellsAreMergedExactly) {
  OccupancyGrid g = GridFromRows({
      "##......##",
      "##..#...##",
      "....#.....",
      "....#####.",
      "#........#",
  });
  g.resolution = 0.5;
  g.origin = Vec2(-1, 2);
  Map map = g;
  RenderInput input;
  input.map = &map;
  input.paths = {{"p", {Vec2(-0.75, 2.25), Vec2(3.75, 4.25)}, "", false}};
  Document doc = RenderAndParse(input);
  ASSERT_TRUE(doc.ok);
  std::vector<const Element*> blocked = doc.WithClass("grid-blocked");
  ASSERT_EQ(blocked.size(), 1u);
  std::set<std::pair<int, int>> expected;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (g.Blocked(i, j)) expected.insert({i, j});
    }
  }
  EXPECT_EQ(CellsOfPath(blocked[0]->attrs.at("d")), expected);
  EXPECT_TRUE(doc.WithClass("obstacle").empty());
  EXPECT_EQ(doc.WithClass("path").size(), 1u);
}

TEST(MergeCellsTest, RandomRastersAreCoveredExactlyOnce) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const int w = 1 + rng() % 40, h = 1 + rng() % 40;
    std::vector<uint8_t> cells(static_cast<size_t>(w) * h);
    const unsigned density = rng() % 100;
    for (auto& c : cells) c = (rng() % 100) < density;
    std::vector<int> count(cells.size(), 0);
    for (const render_internal::CellRect& r : render_internal::MergeCells(w, h, cells)) {
      ASSERT_GT(r.w, 0);
      ASSERT_GT(r.h, 0);
      for (int j = r.j; j < r.j + r.h; ++j) {
        for (int i = r.i; i < r.i + r.w; ++i) {
          ASSERT_TRUE(i >= 0 && j >= 0 && i < w && j < h);
          ++count[j * w + i];
        }
      }
    }
    for (size_t k = 0; k < cells.size(); ++k) ASSERT_EQ(count[k], cells[k] ? 1 : 0) << k;
  }
}

TEST(RenderSvgTest, BigGridStaysSmall) {
  // 1536 x 1504 like the AWS warehouse: walls, shelves and a frame.
  OccupancyGrid g;
  g.name = "big";
  g.width = 1536;
  g.height = 1504;
  g.resolution = 0.02;
  g.blocked.assign(static_cast<size_t>(g.width) * g.height, 0);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const bool frame = i < 4 || j < 4 || i >= g.width - 4 || j >= g.height - 4;
      const bool shelf = (i % 120) < 60 && (j % 80) < 20 && j > 100 && j < 1400;
      g.blocked[j * g.width + i] = frame || shelf;
    }
  }
  Map map = g;
  RenderInput input;
  input.map = &map;
  absl::StatusOr<std::string> svg = RenderSvg(input, {});
  ASSERT_TRUE(svg.ok()) << svg.status();
  EXPECT_LT(svg->size(), 100u * 1024);
  Document doc = ParseXml(*svg);
  ASSERT_TRUE(doc.ok) << doc.error;
  EXPECT_LT(doc.elements.size(), 20u);
  EXPECT_EQ(doc.WithClass("grid-blocked").size(), 1u);
}

TEST(RenderSvgTest, IterationsFadeInOrderAndRastersAreDrawn) {
  Map map = SmallWorld();
  RenderInput input;
  input.map = &map;
  input.iterations = {{Vec2(5, 5), Vec2(30, 45), Vec2(95, 5)},
                      {Vec2(5, 5), Vec2(25, 42), Vec2(95, 5)},
                      {Vec2(5, 5), Vec2(20, 40), Vec2(95, 5)}};
  Raster raster;
  raster.width = 4;
  raster.height = 2;
  raster.resolution = 25;
  raster.free = {1, 1, 0, 0, 0, 1, 1, 0};
  input.rasters = {{&raster, "thinning image", "#aaaaff", 0.5}};
  Document doc = RenderAndParse(input);
  ASSERT_TRUE(doc.ok);
  std::vector<const Element*> its = doc.WithClass("iteration");
  ASSERT_EQ(its.size(), 3u);
  double last = 0;
  for (size_t k = 0; k < its.size(); ++k) {
    EXPECT_EQ(its[k]->attrs.at("data-iteration"), std::to_string(k + 1));
    const double opacity = std::stod(its[k]->attrs.at("stroke-opacity"));
    EXPECT_GT(opacity, last);
    last = opacity;
  }
  std::vector<const Element*> rasters = doc.WithClass("raster");
  ASSERT_EQ(rasters.size(), 1u);
  EXPECT_EQ(CellsOfPath(rasters[0]->attrs.at("d")),
            (std::set<std::pair<int, int>>{{0, 0}, {1, 0}, {1, 1}, {2, 1}}));
  EXPECT_TRUE(AnyTextContains(doc, "thinning image"));
  EXPECT_TRUE(AnyTextContains(doc, "DP iterations: 3"));
}

TEST(RenderSvgTest, SkeletonOfAPreparedMapIsDrawn) {
  auto prepared = PreparedMap::Create(SmallWorld(), PrepareOptions{});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const SkeletonGraph& skeleton = (*prepared)->skeleton();
  ASSERT_GT(skeleton.num_arcs(), 0u);
  RenderInput input = RenderInputFor(**prepared);
  RenderOptions options;
  Document doc = RenderAndParse(input, options);
  ASSERT_TRUE(doc.ok);
  EXPECT_EQ(doc.WithClass("skeleton-vertex").size(), skeleton.num_vertices());
  std::vector<const Element*> arcs = doc.WithClass("skeleton-arcs");
  ASSERT_EQ(arcs.size(), 1u);
  // One subpath per arc, with every polyline point.
  size_t points = 0;
  for (const SkeletonGraph::Arc& arc : skeleton.arcs()) points += arc.polyline.size();
  const std::string& d = arcs[0]->attrs.at("d");
  EXPECT_EQ(static_cast<size_t>(std::count(d.begin(), d.end(), 'M')), skeleton.num_arcs());
  EXPECT_EQ(static_cast<size_t>(std::count(d.begin(), d.end(), ',')), points);
  EXPECT_TRUE(AnyTextContains(doc, absl::StrFormat("skeleton graph: %d vertices, %d arcs",
                                                   skeleton.num_vertices(), skeleton.num_arcs())));

  options.draw_skeleton_vertices = false;
  Document no_vertices = RenderAndParse(input, options);
  EXPECT_TRUE(no_vertices.WithClass("skeleton-vertex").empty());
  EXPECT_EQ(no_vertices.WithClass("skeleton-arcs").size(), 1u);
  options.draw_skeleton = false;
  Document bare = RenderAndParse(input, options);
  EXPECT_TRUE(bare.WithClass("skeleton-vertex").empty());
  EXPECT_TRUE(bare.WithClass("skeleton-arcs").empty());
  EXPECT_FALSE(AnyTextContains(bare, "skeleton graph"));
}

TEST(RenderSvgTest, OriginalMapIsDrawnOverTheInflatedOne) {
  RectWorld w = SmallWorld();
  auto inflated = InflateMap(w, 2.0);
  ASSERT_TRUE(inflated.ok());
  Map original = w;
  RenderInput input;
  input.map = &*inflated;
  input.original_map = &original;
  Document doc = RenderAndParse(input);
  ASSERT_TRUE(doc.ok);
  EXPECT_EQ(doc.WithClass("obstacle").size(), w.obstacles.size());
  EXPECT_EQ(doc.WithClass("obstacle-original").size(), w.obstacles.size());
}

TEST(RenderSvgTest, BadInputIsRefused) {
  RenderInput input;
  EXPECT_EQ(RenderSvg(input, {}).status().code(), absl::StatusCode::kInvalidArgument);
  Map map = SmallWorld();
  input.map = &map;
  RenderOptions tiny;
  tiny.size_px = 0;
  EXPECT_EQ(RenderSvg(input, tiny).status().code(), absl::StatusCode::kInvalidArgument);
  input.paths = {{"nan", {Vec2(1, 1), Vec2(std::nan(""), 2)}, "", false}};
  EXPECT_EQ(RenderSvg(input, {}).status().code(), absl::StatusCode::kInvalidArgument);
  input.paths.clear();
  Raster bad;
  bad.width = 3;
  bad.height = 3;
  bad.free = {1, 0};
  input.rasters = {{&bad, "", "#000", 1.0}};
  EXPECT_EQ(RenderSvg(input, {}).status().code(), absl::StatusCode::kInvalidArgument);
  input.rasters.clear();
  RectWorld invalid = SmallWorld();
  invalid.width = -1;
  Map invalid_map = invalid;
  input.map = &invalid_map;
  EXPECT_EQ(RenderSvg(input, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

uint32_t BigEndian32(const std::string& s, size_t at) {
  return (uint32_t{static_cast<uint8_t>(s[at])} << 24) |
         (uint32_t{static_cast<uint8_t>(s[at + 1])} << 16) |
         (uint32_t{static_cast<uint8_t>(s[at + 2])} << 8) |
         uint32_t{static_cast<uint8_t>(s[at + 3])};
}

TEST(SvgToPngTest, ConvertsAtTheSvgsSize) {
  Map map = SmallWorld();
  RenderInput input;
  input.map = &map;
  input.paths = {{"p", {Vec2(5, 5), Vec2(95, 45)}, "", false}};
  RenderOptions options;
  options.size_px = 300;
  absl::StatusOr<std::string> svg = RenderSvg(input, options);
  ASSERT_TRUE(svg.ok());
  Document doc = ParseXml(*svg);
  ASSERT_TRUE(doc.ok);
  const int width = std::stoi(doc.elements[0].attrs.at("width"));
  const int height = std::stoi(doc.elements[0].attrs.at("height"));

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dpnav_render_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string svg_path = (dir / "a b.svg").string();  // A space: no shell involved.
  const std::string png_path = (dir / "a b.png").string();
  std::ofstream(svg_path) << *svg;
  absl::Status status = ConvertSvgFileToPng(svg_path, png_path);
  if (absl::IsFailedPrecondition(status)) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << status;
  }
  ASSERT_TRUE(status.ok()) << status;
  const std::string png = ReadAll(png_path);
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(png, 16), static_cast<uint32_t>(width));
  EXPECT_EQ(BigEndian32(png, 20), static_cast<uint32_t>(height));

  // A missing input is an error, not a crash.
  EXPECT_EQ(ConvertSvgFileToPng((dir / "missing.svg").string(), png_path).code(),
            absl::StatusCode::kInternal);
  std::filesystem::remove_all(dir);
}

TEST(SvgToPngTest, InMemoryConversionAndStopConditions) {
  RectWorld world{"w", 100, 50, {Box{Vec2(10, 10), Vec2(20, 40)}}};
  Map map = world;
  RenderInput input;
  input.map = &map;
  RenderOptions options;
  options.size_px = 120;
  absl::StatusOr<std::string> svg = RenderSvg(input, options);
  ASSERT_TRUE(svg.ok());
  absl::StatusOr<std::string> png = SvgToPng(*svg);
  if (absl::IsFailedPrecondition(png.status())) GTEST_SKIP() << png.status();
  ASSERT_TRUE(png.ok()) << png.status();
  ASSERT_GT(png->size(), 24u);
  EXPECT_EQ(png->substr(0, 8), "\x89PNG\r\n\x1a\n");
  // A stop that has already fired: the converter is not run (or is killed).
  const StopCondition expired(absl::Now() - absl::Seconds(1), nullptr);
  EXPECT_EQ(SvgToPng(*svg, expired).status().code(), absl::StatusCode::kDeadlineExceeded);
  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  EXPECT_EQ(SvgToPng(*svg, cancelled).status().code(), absl::StatusCode::kCancelled);
  // Not SVG: the converter fails, and that is an error, not a crash.
  EXPECT_EQ(SvgToPng("not an svg").status().code(), absl::StatusCode::kInternal);
}

size_t Count(const std::vector<uint8_t>& v) { return std::count(v.begin(), v.end(), 1); }

TEST(ThinningAfterTest, StepsShrinkMonotonicallyToTheFullThinning) {
  // A free field with two obstacles, 60 x 40 cells.
  Raster free;
  free.width = 60;
  free.height = 40;
  free.free.assign(60 * 40, 1);
  for (int j = 10; j < 30; ++j) {
    for (int i = 15; i < 25; ++i) free.free[j * 60 + i] = 0;
    for (int i = 38; i < 45; ++i) free.free[j * 60 + i] = 0;
  }
  auto zero = ThinningAfter(free, 0);
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(zero->image.free, free.free);
  EXPECT_EQ(zero->iterations, 0);

  std::vector<uint8_t> reference = free.free;
  ThinningStats stats;
  ASSERT_TRUE(ThinZhangSuen(&reference, free.width, free.height, &stats));
  for (uint8_t& v : reference) v = v != 0;
  ASSERT_GT(stats.iterations, 3);

  std::vector<uint8_t> previous = free.free;
  for (int n = 1; n <= stats.iterations + 2; ++n) {
    auto snap = ThinningAfter(free, n);
    ASSERT_TRUE(snap.ok()) << snap.status();
    // Thinning only deletes: each step is a subset of the one before.
    for (size_t k = 0; k < previous.size(); ++k) {
      ASSERT_LE(snap->image.free[k], previous[k]) << "n=" << n << " k=" << k;
    }
    if (n < stats.iterations) {
      EXPECT_FALSE(snap->finished);
      EXPECT_EQ(snap->iterations, n);
      EXPECT_LT(Count(snap->image.free), Count(previous)) << n;
      EXPECT_GT(Count(snap->image.free), Count(reference)) << n;
    }
    if (n > stats.iterations) {
      EXPECT_TRUE(snap->finished);
      EXPECT_EQ(snap->image.free, reference);
    }
    previous = snap->image.free;
  }
  auto final_image = ThinningAfter(free, -1);
  ASSERT_TRUE(final_image.ok());
  EXPECT_TRUE(final_image->finished);
  EXPECT_EQ(final_image->iterations, stats.iterations);
  EXPECT_EQ(final_image->image.free, reference);

  // The caller's stop still stops it.
  StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  EXPECT_EQ(ThinningAfter(free, 5, cancelled).status().code(), absl::StatusCode::kCancelled);
  Raster bad = free;
  bad.free.pop_back();
  EXPECT_EQ(ThinningAfter(bad, 5).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(DpIterationsTest, EachStepIsRefineDpWithThatManyIterations) {
  RectWorld w;
  w.name = "dp";
  w.width = 100;
  w.height = 100;
  w.obstacles = {Box{Vec2(40, 20), Vec2(60, 80)}};
  RectCollisionChecker checker(w);
  // A detour well away from the obstacle, as a skeleton path would be.
  const Polyline initial = {Vec2(10, 50), Vec2(20, 90), Vec2(50, 95), Vec2(80, 90), Vec2(90, 50)};
  ASSERT_TRUE(checker.PathFree(initial));
  DpOptions dp;
  dp.window = 3;
  dp.cell_size = 1;
  dp.max_iterations = 1000;
  dp.tolerance = 1e-9;
  Polyline full;
  PlanCounters counters;
  ASSERT_EQ(RefineDp(initial, checker, dp, {}, &full, &counters), PlanOutcome::kOk);
  ASSERT_LT(PathLength(full), PathLength(initial));

  auto its = DpIterations(initial, checker, dp, 1000);
  ASSERT_TRUE(its.ok()) << its.status();
  ASSERT_GE(its->size(), 2u);
  EXPECT_EQ(its->back(), full);
  double last = PathLength(initial);
  for (size_t k = 0; k < its->size(); ++k) {
    const double len = PathLength((*its)[k]);
    EXPECT_LT(len, last) << k;
    last = len;
    EXPECT_TRUE(checker.PathFree((*its)[k])) << k;
    DpOptions limited = dp;
    limited.max_iterations = static_cast<int>(k + 1);
    Polyline expected;
    ASSERT_EQ(RefineDp(initial, checker, limited, {}, &expected, nullptr), PlanOutcome::kOk);
    EXPECT_EQ((*its)[k], expected) << k;
  }
  auto few = DpIterations(initial, checker, dp, 3);
  ASSERT_TRUE(few.ok());
  EXPECT_LE(few->size(), 3u);
  ASSERT_FALSE(few->empty());
  EXPECT_EQ(few->back(), full);
  EXPECT_EQ(DpIterations(initial, checker, dp, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PlanPicturePathsTest, SkeletonPathFirstThenPlannersAndTheirIterations) {
  auto prepared = PreparedMap::Create(SmallWorld(), PrepareOptions{});
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  PictureRequest req;
  req.start = Vec2(5, 45);
  req.goal = Vec2(95, 5);
  req.planners = {PlannerKind::kVisibility, PlannerKind::kDp, PlannerKind::kDpPlus};
  req.iterations = true;
  auto pics = PlanPicturePaths(**prepared, req);
  ASSERT_TRUE(pics.ok()) << pics.status();
  ASSERT_EQ(pics->paths.size(), 4u);
  EXPECT_TRUE(pics->paths[0].dashed);
  EXPECT_EQ(pics->paths[1].label, "visibility");
  EXPECT_EQ(pics->paths[2].label, "dp");
  EXPECT_EQ(pics->paths[3].label, "dp_plus");
  const CollisionChecker& checker = (*prepared)->checker();
  for (const RenderPath& p : pics->paths) {
    EXPECT_TRUE(checker.PathFree(p.points)) << p.label;
    EXPECT_EQ(p.points.front(), req.start);
    EXPECT_EQ(p.points.back(), req.goal);
  }
  const double initial = PathLength(pics->paths[0].points);
  const double optimal = PathLength(pics->paths[1].points);
  EXPECT_LE(PathLength(pics->paths[2].points), initial);
  EXPECT_GE(PathLength(pics->paths[2].points), optimal - 1e-9);
  EXPECT_GE(PathLength(pics->paths[3].points), optimal - 1e-9);
  // The iterations run from the skeleton path to the dp planner's path.
  if (PathLength(pics->paths[2].points) < initial) {
    ASSERT_FALSE(pics->iterations.empty());
    EXPECT_EQ(pics->iterations.back(), pics->paths[2].points);
  }
  EXPECT_EQ(pics->results.size(), 4u);

  // A failed query is a note, not an error.
  req.start = Vec2(15, 20);  // Inside obstacle 0.
  auto failed = PlanPicturePaths(**prepared, req);
  ASSERT_TRUE(failed.ok()) << failed.status();
  EXPECT_TRUE(failed->paths.empty());
  EXPECT_TRUE(failed->iterations.empty());
  ASSERT_FALSE(failed->notes.empty());
  EXPECT_NE(failed->notes[0].find("START_OCCUPIED"), std::string::npos) << failed->notes[0];
  // Bad DP options are an error.
  req.start = Vec2(5, 45);
  req.dp.window = 99;
  EXPECT_EQ(PlanPicturePaths(**prepared, req).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace dpnav
