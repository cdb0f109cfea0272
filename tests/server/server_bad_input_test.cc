// The server's bad-input table over RPC, second part: the malformed inputs
// that the table in server_rpc_test.cc (ServerMalformedRequests) does not
// hold -- negative, zero and infinite sizes and resolutions in every map
// kind and format, obstacles with NaN / infinite / inverted corners, rasters
// and obstacle counts over the limits, broken PGM / YAML / JSON bytes, YAML
// image paths that escape or are absolute, W = 16 and 10^6 in batches,
// infinite points in every call, oversized messages of every call, and
// duplicate deletes. Each row (its own test, named after it) gets its
// documented status code (server/README.md) and a message, against an
// in-process server on loopback; then that server still plans and holds only
// its one good map. Also: what is NOT an error (W = 0 is the default; a YAML
// image path is only a label over RPC, so the server never opens a file).
#include <cmath>

#include "absl/strings/match.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/param_name.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

using C = grpc::StatusCode;
using Stub_ = v1::PathPlanner::Stub;

constexpr int kMaxMessageBytes = 8 << 20;
const double kNan = std::nan("");
const double kInf = INFINITY;
const char kUnknownId[] = "m_fedcba9876543210fedcba9876543210";

struct Case {
  std::string what;
  std::function<grpc::Status(Stub_&, const std::string& id)> call;
  grpc::StatusCode code;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.what; }

grpc::Status Register(Stub_& stub, const v1::Map& map,
                      const std::function<void(v1::RegisterMapRequest*)>& mutate = {}) {
  v1::RegisterMapRequest req;
  *req.mutable_map() = map;
  if (mutate) mutate(&req);
  v1::RegisterMapResponse resp;
  auto ctx = Ctx();
  return stub.RegisterMap(ctx.get(), req, &resp);
}

// The wall world with `mutate` applied to its RectWorld.
grpc::Status RegisterRect(Stub_& stub, const std::function<void(v1::RectWorld*)>& mutate) {
  v1::Map m = RectWorldMap();
  mutate(m.mutable_rect_world());
  return Register(stub, m);
}

grpc::Status RegisterGrid(Stub_& stub, const std::function<void(v1::OccupancyGrid*)>& mutate) {
  v1::Map m = GridMap();
  mutate(m.mutable_grid());
  return Register(stub, m);
}

grpc::Status RegisterEncoded(Stub_& stub, v1::EncodedMap::Format format, const std::string& data,
                             const std::string& image = "") {
  v1::Map m;
  m.mutable_encoded()->set_format(format);
  m.mutable_encoded()->set_data(data);
  m.mutable_encoded()->set_image(image);
  return Register(stub, m);
}

grpc::Status Plan(Stub_& stub, const std::string& id,
                  const std::function<void(v1::PlanPathRequest*)>& mutate) {
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  mutate(&req);
  v1::PlanPathResponse resp;
  auto ctx = Ctx();
  return stub.PlanPath(ctx.get(), req, &resp);
}

grpc::Status Batch(Stub_& stub, const std::string& id, int n,
                   const std::function<void(v1::PlanPathsRequest*)>& mutate) {
  v1::PlanPathsRequest req;
  req.set_map_id(id);
  for (int k = 0; k < n; ++k) {
    v1::PlanQuery* q = req.add_queries();
    *q->mutable_start() = P(10, 50);
    *q->mutable_goal() = P(90, 50);
  }
  mutate(&req);
  v1::PlanPathsResponse resp;
  auto ctx = Ctx();
  return stub.PlanPaths(ctx.get(), req, &resp);
}

grpc::Status Validate(Stub_& stub, const std::string& id, const std::vector<v1::Point>& pts,
                      std::optional<double> radius = {}) {
  v1::ValidatePathRequest req;
  req.set_map_id(id);
  for (const auto& p : pts) *req.add_path() = p;
  if (radius) req.set_robot_radius(*radius);
  v1::ValidatePathResponse resp;
  auto ctx = Ctx();
  return stub.ValidatePath(ctx.get(), req, &resp);
}

grpc::Status Delete(Stub_& stub, const std::string& id) {
  v1::DeleteMapRequest req;
  req.set_map_id(id);
  v1::DeleteMapResponse resp;
  auto ctx = Ctx();
  return stub.DeleteMap(ctx.get(), req, &resp);
}

grpc::Status Get(Stub_& stub, const std::string& id) {
  v1::GetMapRequest req;
  req.set_map_id(id);
  v1::GetMapResponse resp;
  auto ctx = Ctx();
  return stub.GetMap(ctx.get(), req, &resp);
}

std::string PgmHeaderOnly() { return absl::StrCat("P5\n", kGridW, " "); }

std::string RosYamlNaming(const std::string& image, double resolution = 0.5) {
  return absl::StrCat("image: ", image, "\nresolution: ", resolution,
                      "\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
}

// A registered throwaway map (a second wall), for the delete cases.
std::string RegisterThrowaway(Stub_& stub, double x) {
  v1::Map m = RectWorldMap("throwaway");
  m.mutable_rect_world()->mutable_obstacles(0)->set_min_x(x);
  m.mutable_rect_world()->mutable_obstacles(0)->set_max_x(x + 5);
  return MustRegister(stub, m);
}

// The rows: each a call against the server (given the id of its one good
// map) and the status code it must get.
const std::vector<Case>& BadInputCases() {
  static const auto* const cases = new std::vector<Case>{
      // RegisterMap: rectangle worlds.
      {"negative rect width",
       [](auto& s, auto&) { return RegisterRect(s, [](auto* w) { w->set_width(-100); }); },
       C::INVALID_ARGUMENT},
      {"infinite rect height",
       [](auto& s, auto&) { return RegisterRect(s, [](auto* w) { w->set_height(kInf); }); },
       C::INVALID_ARGUMENT},
      {"zero width and height",
       [](auto& s, auto&) {
         return RegisterRect(s, [](auto* w) {
           w->set_width(0);
           w->set_height(0);
         });
       },
       C::INVALID_ARGUMENT},
      {"obstacle with min > max",
       [](auto& s, auto&) {
         return RegisterRect(s, [](auto* w) { w->mutable_obstacles(0)->set_max_x(10); });
       },
       C::INVALID_ARGUMENT},
      {"obstacle with a NaN corner",
       [](auto& s, auto&) {
         return RegisterRect(s, [](auto* w) { w->mutable_obstacles(0)->set_min_y(kNan); });
       },
       C::INVALID_ARGUMENT},
      {"obstacle with an infinite corner",
       [](auto& s, auto&) {
         return RegisterRect(s, [](auto* w) { w->mutable_obstacles(0)->set_max_y(kInf); });
       },
       C::INVALID_ARGUMENT},
      {"raster over --max-map-cells (resolution 0.01 on 100 x 100)",
       [](auto& s, auto&) {
         return Register(s, RectWorldMap(),
                         [](auto* r) { r->mutable_options()->set_raster_resolution(0.01); });
       },
       C::RESOURCE_EXHAUSTED},
      {"negative raster resolution",
       [](auto& s, auto&) {
         return Register(s, RectWorldMap(),
                         [](auto* r) { r->mutable_options()->set_raster_resolution(-1); });
       },
       C::INVALID_ARGUMENT},
      {"NaN raster resolution",
       [](auto& s, auto&) {
         return Register(s, RectWorldMap(),
                         [](auto* r) { r->mutable_options()->set_raster_resolution(kNan); });
       },
       C::INVALID_ARGUMENT},
      {"infinite preparation radius",
       [](auto& s, auto&) {
         return Register(s, RectWorldMap(),
                         [](auto* r) { r->mutable_options()->set_robot_radius(kInf); });
       },
       C::INVALID_ARGUMENT},
      {"100001 obstacles",
       [](auto& s, auto&) {
         return RegisterRect(s, [](auto* w) {
           for (int k = 0; k < 100000; ++k) *w->add_obstacles() = w->obstacles(0);
         });
       },
       C::RESOURCE_EXHAUSTED},
      // RegisterMap: raw grids.
      {"zero grid resolution",
       [](auto& s, auto&) { return RegisterGrid(s, [](auto* g) { g->set_resolution(0); }); },
       C::INVALID_ARGUMENT},
      {"NaN grid resolution",
       [](auto& s, auto&) { return RegisterGrid(s, [](auto* g) { g->set_resolution(kNan); }); },
       C::INVALID_ARGUMENT},
      {"zero grid width",
       [](auto& s, auto&) {
         return RegisterGrid(s, [](auto* g) {
           g->set_width(0);
           g->clear_cells();
         });
       },
       C::INVALID_ARGUMENT},
      {"grid over --max-map-cells (2048 x 1024)",
       [](auto& s, auto&) {
         return RegisterGrid(s, [](auto* g) {
           g->set_width(2048);
           g->set_height(1024);
           g->set_cells(std::string(2048 * 1024, '\0'));
         });
       },
       C::RESOURCE_EXHAUSTED},
      {"infinite grid origin",
       [](auto& s, auto&) {
         return RegisterGrid(s, [](auto* g) { g->mutable_origin()->set_x(kInf); });
       },
       C::INVALID_ARGUMENT},
      // RegisterMap: encoded formats.
      {"MovingAI 10^9 x 10^9 header",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_MOVINGAI,
                                "type octile\nheight 1000000000\nwidth 1000000000\nmap\n");
       },
       C::RESOURCE_EXHAUSTED},
      {"MovingAI negative height",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_MOVINGAI,
                                "type octile\nheight -3\nwidth 3\nmap\n...\n");
       },
       C::INVALID_ARGUMENT},
      {"MovingAI zero width",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_MOVINGAI,
                                "type octile\nheight 1\nwidth 0\nmap\n\n");
       },
       C::INVALID_ARGUMENT},
      {"PGM cut inside its header",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML, RosYaml(), PgmHeaderOnly());
       },
       C::INVALID_ARGUMENT},
      {"PGM with a bad magic",
       [](auto& s, auto&) {
         std::string pgm = RosPgm();
         pgm[1] = '9';
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML, RosYaml(), pgm);
       },
       C::INVALID_ARGUMENT},
      {"PGM 10^9 x 10^9 header",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML, RosYaml(),
                                "P5\n1000000000 1000000000\n255\n");
       },
       C::RESOURCE_EXHAUSTED},
      {"YAML image escaping with ../ and no image bytes",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML,
                                RosYamlNaming("../../etc/passwd"));
       },
       C::INVALID_ARGUMENT},
      {"YAML image at an absolute path and no image bytes",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML, RosYamlNaming("/etc/hostname"));
       },
       C::INVALID_ARGUMENT},
      {"YAML zero resolution",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML, RosYamlNaming("tiny.pgm", 0),
                                RosPgm());
       },
       C::INVALID_ARGUMENT},
      {"YAML negative resolution",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML, RosYamlNaming("tiny.pgm", -1),
                                RosPgm());
       },
       C::INVALID_ARGUMENT},
      {"bytes that are not YAML",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_ROS_YAML,
                                "image: [unclosed\n  - :", RosPgm());
       },
       C::INVALID_ARGUMENT},
      {"image bytes with a MovingAI map",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_MOVINGAI, MovingAiText(), RosPgm());
       },
       C::INVALID_ARGUMENT},
      {"truncated JSON world",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_RECT_WORLD_JSON,
                                R"({"width": 100, "height": 100, "obstacles": [{"min_x": 4)");
       },
       C::INVALID_ARGUMENT},
      {"JSON world with a negative width",
       [](auto& s, auto&) {
         return RegisterEncoded(s, v1::EncodedMap::FORMAT_RECT_WORLD_JSON,
                                R"({"width": -100, "height": 100, "obstacles": []})");
       },
       C::INVALID_ARGUMENT},
      {"unknown encoded format number",
       [](auto& s, auto&) {
         return RegisterEncoded(s, static_cast<v1::EncodedMap::Format>(77), MovingAiText());
       },
       C::INVALID_ARGUMENT},
      {"RegisterMap over --max-message-bytes",
       [](auto& s, auto&) {
         return RegisterGrid(s, [](auto* g) {
           g->set_width(4096);
           g->set_height(4096);
           g->set_cells(std::string(4096 * 4096, '\0'));
         });
       },
       C::RESOURCE_EXHAUSTED},
      // PlanPath / PlanPaths.
      {"W = 16",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_options()->set_window(16); });
       },
       C::INVALID_ARGUMENT},
      {"iterations = 10001",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_options()->set_max_iterations(10001); });
       },
       C::INVALID_ARGUMENT},
      {"NaN goal tolerance",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_options()->set_goal_tolerance(kNan); });
       },
       C::INVALID_ARGUMENT},
      {"infinite cell size",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_options()->set_cell_size(kInf); });
       },
       C::INVALID_ARGUMENT},
      {"negative cell size",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_options()->set_cell_size(-0.5); });
       },
       C::INVALID_ARGUMENT},
      {"-infinite start y",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_start()->set_y(-kInf); });
       },
       C::INVALID_ARGUMENT},
      {"NaN goal x",
       [](auto& s, auto& m) { return Plan(s, m, [](auto* r) { r->mutable_goal()->set_x(kNan); }); },
       C::INVALID_ARGUMENT},
      {"infinite planning radius",
       [](auto& s, auto& m) {
         return Plan(s, m, [](auto* r) { r->mutable_options()->set_robot_radius(kInf); });
       },
       C::INVALID_ARGUMENT},
      {"batch with W = 10^6",
       [](auto& s, auto& m) {
         return Batch(s, m, 2, [](auto* r) { r->mutable_options()->set_window(1000000); });
       },
       C::INVALID_ARGUMENT},
      {"batch with an unknown planner",
       [](auto& s, auto& m) {
         return Batch(s, m, 2, [](auto* r) {
           r->mutable_options()->set_planner(static_cast<v1::Planner>(-3));
         });
       },
       C::INVALID_ARGUMENT},
      {"batch with a malformed map id",
       [](auto& s, auto&) { return Batch(s, "m_XYZ", 1, [](auto*) {}); }, C::INVALID_ARGUMENT},
      {"PlanPaths over --max-message-bytes",
       [](auto& s, auto& m) {
         // 400k queries of ~50 bytes: ~20 MB, refused before --max-batch.
         return Batch(s, m, 400000, [](auto*) {});
       },
       C::RESOURCE_EXHAUSTED},
      {"PlanPath over --max-message-bytes (a huge map id)",
       [](auto& s, auto&) { return Plan(s, std::string(kMaxMessageBytes + 1, 'm'), [](auto*) {}); },
       C::RESOURCE_EXHAUSTED},
      // ValidatePath.
      {"infinite path point",
       [](auto& s, auto& m) {
         return Validate(s, m, {P(1, 1), P(kInf, 2), P(3, 3)});
       },
       C::INVALID_ARGUMENT},
      {"one point, NaN", [](auto& s, auto& m) { return Validate(s, m, {P(kNan, kNan)}); },
       C::INVALID_ARGUMENT},
      {"infinite validation radius",
       [](auto& s, auto& m) {
         return Validate(s, m, {P(1, 1), P(2, 2)}, kInf);
       },
       C::INVALID_ARGUMENT},
      {"NaN validation radius",
       [](auto& s, auto& m) {
         return Validate(s, m, {P(1, 1), P(2, 2)}, kNan);
       },
       C::INVALID_ARGUMENT},
      {"path with a malformed map id",
       [](auto& s, auto&) {
         return Validate(s, "M_0123456789ABCDEF0123456789ABCDEF", {P(1, 1), P(2, 2)});
       },
       C::INVALID_ARGUMENT},
      {"ValidatePath over --max-message-bytes",
       [](auto& s, auto& m) {
         // 600k points of ~22 bytes: ~13 MB, refused before --max-path-points.
         return Validate(s, m, std::vector<v1::Point>(600000, P(1.5, 2.5)));
       },
       C::RESOURCE_EXHAUSTED},
      // Map administration.
      {"delete the same map twice",
       [](auto& s, auto&) {
         const std::string t = RegisterThrowaway(s, 10);
         const grpc::Status first = Delete(s, t);
         if (!first.ok()) return first;
         return Delete(s, t);
       },
       C::NOT_FOUND},
      {"get a deleted map",
       [](auto& s, auto&) {
         const std::string t = RegisterThrowaway(s, 20);
         const grpc::Status first = Delete(s, t);
         if (!first.ok()) return first;
         return Get(s, t);
       },
       C::NOT_FOUND},
      {"plan on a deleted map",
       [](auto& s, auto&) {
         const std::string t = RegisterThrowaway(s, 30);
         const grpc::Status first = Delete(s, t);
         if (!first.ok()) return first;
         return Plan(s, t, [](auto*) {});
       },
       C::NOT_FOUND},
      {"delete an empty id", [](auto& s, auto&) { return Delete(s, ""); }, C::INVALID_ARGUMENT},
      {"delete a malformed id", [](auto& s, auto&) { return Delete(s, "m_../../x"); },
       C::INVALID_ARGUMENT},
      {"get a malformed id", [](auto& s, auto&) { return Get(s, std::string(33, 'a')); },
       C::INVALID_ARGUMENT},
      {"validate on an unknown map",
       [](auto& s, auto&) {
         return Validate(s, kUnknownId, {P(1, 1), P(2, 2)});
       },
       C::NOT_FOUND},
  };
  return *cases;
}

class ServerBadInputTable : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    ServerOptions o = TestOptions();
    o.max_message_bytes = kMaxMessageBytes;
    o.max_map_cells = 1 << 20;
    server_ = StartServer(o);
    stub_ = Stub(server_->address());
    id_ = MustRegister(*stub_, RectWorldMap());
  }

  std::unique_ptr<Server> server_;
  std::unique_ptr<Stub_> stub_;
  std::string id_;
};

TEST_P(ServerBadInputTable, GetsItsDocumentedCodeAndAMessage) {
  const Case& c = GetParam();
  const grpc::Status s = c.call(*stub_, id_);
  EXPECT_EQ(s.error_code(), c.code) << c.what << ": " << s.error_message();
  EXPECT_FALSE(s.error_message().empty()) << c.what;
  EXPECT_LT(s.error_message().size(), 2000u) << c.what;  // A message, not an echo.
  // It did not hurt the server: the good map still plans, and nothing but it
  // is registered (a failed registration left no trace).
  EXPECT_TRUE(Plan(*stub_, id_, [](auto*) {}).ok());
  v1::ListMapsResponse list;
  auto ctx = Ctx();
  ASSERT_TRUE(stub_->ListMaps(ctx.get(), {}, &list).ok());
  ASSERT_EQ(list.maps_size(), 1);
  EXPECT_EQ(list.maps(0).map_id(), id_);
}

INSTANTIATE_TEST_SUITE_P(Rows, ServerBadInputTable, ::testing::ValuesIn(BadInputCases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return ::dpnav::testing::ParamTestName(info.param.what);
                         });

// Not errors, on purpose: W = 0 and the other zero options mean "the
// default" (proto3 cannot tell 0 from unset), and a ROS YAML's image path is
// only a label over RPC -- the image travels in the request, the server
// opens no file, so a path that escapes is harmless there (the CLI and the
// client library refuse it when they read files).
TEST(ServerBadInput, ZeroOptionsAreDefaultsAndYamlImagePathsAreOnlyLabels) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
  req.mutable_options()->set_window(0);
  req.mutable_options()->set_cell_size(0);
  req.mutable_options()->set_max_iterations(0);
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPath(ctx.get(), req, &plan);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(plan.outcome(), v1::OUTCOME_OK);

  const std::string ros = MustRegister(*stub, RosMap());
  for (const char* image : {"../../etc/passwd", "/etc/hostname"}) {
    v1::Map m = RosMap();
    m.mutable_encoded()->set_data(absl::StrCat("image: ", image, "\nresolution: 0.5\n",
                                               "origin: [-1.0, -2.0, 0.0]\nnegate: 0\n"
                                               "occupied_thresh: 0.65\nfree_thresh: 0.196\n"));
    v1::RegisterMapResponse resp;
    ASSERT_TRUE(testing::Register(*stub, m, &resp).ok()) << image;
    // The same grid as the inline image: the same id, nothing read from disk.
    EXPECT_EQ(resp.map_id(), ros) << image;
  }
}

}  // namespace
}  // namespace dpnav::server
