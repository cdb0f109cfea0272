// RenderPath over gRPC on a real in-process server (loopback): the picture
// of a registered map parses as SVG with the obstacle, skeleton, path,
// start/goal and legend elements; PNG output is a PNG; bad requests and
// planning outcomes get the codes of the status table.
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/planning/stop_condition.h"
#include "gtest/gtest.h"
#include "server/render_handler.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/param_name.h"
#include "tests/testing/svg_check.h"

namespace dpnav::server::testing {
namespace {

using dpnav::testing::ParsedSvg;
using dpnav::testing::ParseSvgText;

class ServerRenderPathTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartServer(TestOptions());
    ASSERT_NE(server_, nullptr);
    stub_ = Stub(server_->address());
    wall_id_ = MustRegister(*stub_, RectWorldMap());
    ASSERT_FALSE(wall_id_.empty());
  }

  // Around the wall x 40..60, y 20..80 of the 100 x 100 world.
  v1::RenderPathRequest WallRequest() const {
    v1::RenderPathRequest r;
    r.set_map_id(wall_id_);
    *r.mutable_start() = P(10, 50);
    *r.mutable_goal() = P(90, 50);
    r.set_size_px(400);
    return r;
  }

  grpc::Status Render(const v1::RenderPathRequest& r, v1::RenderPathResponse* response,
                      absl::Duration timeout = absl::Seconds(30)) {
    auto ctx = Ctx(timeout);
    return stub_->RenderPath(ctx.get(), r, response);
  }

  std::unique_ptr<Server> server_;
  std::unique_ptr<v1::PathPlanner::Stub> stub_;
  std::string wall_id_;
};

TEST_F(ServerRenderPathTest, SvgHasObstacleSkeletonPathsStartGoalAndLegend) {
  v1::RenderPathRequest req = WallRequest();
  req.set_show_iterations(true);
  req.set_units("mm");
  v1::RenderPathResponse resp;
  const grpc::Status s = Render(req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_EQ(resp.content_type(), "image/svg+xml");
  EXPECT_EQ(resp.format(), v1::IMAGE_FORMAT_SVG);

  // Skeleton first, then the default planners dp and dp_plus, all found.
  ASSERT_EQ(resp.paths_size(), 3);
  EXPECT_EQ(resp.paths(0).planner(), v1::PLANNER_SKELETON);
  EXPECT_EQ(resp.paths(0).label(), "skeleton (initial)");
  EXPECT_EQ(resp.paths(1).planner(), v1::PLANNER_DP);
  EXPECT_EQ(resp.paths(1).label(), "dp");
  EXPECT_EQ(resp.paths(2).planner(), v1::PLANNER_DP_PLUS);
  EXPECT_EQ(resp.paths(2).label(), "dp_plus");
  // The shortest way round the wall: over its top or bottom corner pair.
  const double exact = 2 * std::hypot(30.0, 30.0) + 20;
  for (const v1::RenderedPath& p : resp.paths()) {
    EXPECT_EQ(p.outcome(), v1::OUTCOME_OK) << p.label() << ": " << p.message();
    EXPECT_GE(p.length(), exact - 1e-6) << p.label();
    EXPECT_GE(p.points(), 2u) << p.label();
  }
  EXPECT_LE(resp.paths(2).length(), resp.paths(0).length() + 1e-9);
  EXPECT_NEAR(resp.paths(2).length(), exact, 1e-6);

  const ParsedSvg svg = ParseSvgText(resp.image());
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.root, "svg");
  EXPECT_EQ(svg.Count("obstacle"), 1u);
  EXPECT_EQ(svg.Count("skeleton-arcs"), 1u);
  EXPECT_GT(svg.Count("skeleton-vertex"), 0u);
  ASSERT_EQ(svg.Count("path"), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(svg.by_class.at("path")[k].at("data-label"), resp.paths(k).label());
  }
  EXPECT_EQ(svg.Count("iteration"), static_cast<size_t>(resp.iteration_lengths_size()));
  EXPECT_GT(resp.iteration_lengths_size(), 0);
  EXPECT_EQ(svg.Count("start"), 1u);
  EXPECT_EQ(svg.Count("goal"), 1u);
  EXPECT_EQ(svg.Count("legend"), 1u);
  EXPECT_NE(svg.text.find("dp_plus: length"), std::string::npos) << svg.text;
  EXPECT_NE(svg.text.find("mm"), std::string::npos);
  EXPECT_NE(svg.text.find("wall"), std::string::npos);  // The map's name is the title.
}

TEST_F(ServerRenderPathTest, FlagsAndPlannersChangeThePicture) {
  v1::RenderPathRequest req = WallRequest();
  req.set_show_skeleton(false);
  req.add_planners(v1::PLANNER_VISIBILITY);
  req.set_title("fleet <view> & more");
  v1::RenderPathResponse resp;
  ASSERT_TRUE(Render(req, &resp).ok());
  ASSERT_EQ(resp.paths_size(), 2);
  EXPECT_EQ(resp.paths(1).label(), "visibility");
  EXPECT_EQ(resp.iteration_lengths_size(), 0);
  const ParsedSvg svg = ParseSvgText(resp.image());
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("skeleton-arcs"), 0u);
  EXPECT_EQ(svg.Count("skeleton-vertex"), 0u);
  EXPECT_EQ(svg.Count("iteration"), 0u);
  EXPECT_EQ(svg.Count("path"), 2u);
  EXPECT_NE(svg.text.find("fleet <view> & more"), std::string::npos);
}

TEST_F(ServerRenderPathTest, YDownPutsTheStartNearTheTop) {
  const std::string grid_id = MustRegister(*stub_, GridMap());
  v1::RenderPathRequest req;
  req.set_map_id(grid_id);
  *req.mutable_start() = P(1.5, 1.5);
  *req.mutable_goal() = P(6.5, 1.5);
  req.set_size_px(80);  // 10 px per cell on the 8 x 6 grid.
  for (bool down : {false, true}) {
    req.set_y_down(down);
    v1::RenderPathResponse resp;
    ASSERT_TRUE(Render(req, &resp).ok());
    const ParsedSvg svg = ParseSvgText(resp.image());
    ASSERT_TRUE(svg.ok) << svg.error;
    EXPECT_EQ(svg.Count("grid-blocked"), 1u);
    ASSERT_EQ(svg.Count("start"), 1u);
    ASSERT_EQ(svg.Count("map-area"), 1u);
    const auto& area = svg.by_class.at("map-area")[0];
    const double top = std::stod(area.at("y"));
    const double bottom = top + std::stod(area.at("height"));
    const double cy = std::stod(svg.by_class.at("start")[0].at("cy"));
    EXPECT_DOUBLE_EQ(down ? cy - top : bottom - cy, 15) << "y_down " << down;
  }
}

TEST_F(ServerRenderPathTest, PngStartsWithThePngSignature) {
  if (std::system("command -v rsvg-convert > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "rsvg-convert (librsvg2-bin) is not installed";
  }
  v1::RenderPathRequest req = WallRequest();
  req.set_format(v1::IMAGE_FORMAT_PNG);
  req.set_size_px(200);
  v1::RenderPathResponse resp;
  const grpc::Status s = Render(req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  EXPECT_EQ(resp.content_type(), "image/png");
  ASSERT_GT(resp.image().size(), 8u);
  EXPECT_EQ(resp.image().substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(resp.paths_size(), 3);
}

// A bad RenderPath request: `change` applied to the wall request.
struct BadRender {
  const char* what;
  std::function<void(v1::RenderPathRequest*)> change;
  grpc::StatusCode code;
};

void PrintTo(const BadRender& c, std::ostream* os) { *os << c.what; }

class ServerRenderBadRequests : public ServerRenderPathTest,
                                public ::testing::WithParamInterface<BadRender> {};

TEST_P(ServerRenderBadRequests, GetTheirCodes) {
  const BadRender& c = GetParam();
  v1::RenderPathRequest req = WallRequest();
  c.change(&req);
  v1::RenderPathResponse resp;
  const grpc::Status s = Render(req, &resp);
  EXPECT_EQ(s.error_code(), c.code) << c.what << ": " << s.error_message();
  EXPECT_FALSE(s.error_message().empty()) << c.what;
}

INSTANTIATE_TEST_SUITE_P(
    Rows, ServerRenderBadRequests,
    ::testing::ValuesIn(std::vector<BadRender>{
        {"unknown map id", [](auto* r) { r->set_map_id("m_0123456789abcdef0123456789abcdef"); },
         grpc::StatusCode::NOT_FOUND},
        {"malformed map id", [](auto* r) { r->set_map_id("world"); },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"size too small", [](auto* r) { r->set_size_px(8); }, grpc::StatusCode::INVALID_ARGUMENT},
        {"size too large", [](auto* r) { r->set_size_px(5000); },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"unknown planner", [](auto* r) { r->add_planners(static_cast<v1::Planner>(42)); },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"planner twice",
         [](auto* r) {
           r->add_planners(v1::PLANNER_DP);
           r->add_planners(v1::PLANNER_DP);
         },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"too many planners",
         [](auto* r) {
           for (int k = 0; k < 5; ++k) r->add_planners(static_cast<v1::Planner>(k));
         },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"unknown format", [](auto* r) { r->set_format(static_cast<v1::ImageFormat>(9)); },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"too many iterations drawn", [](auto* r) { r->set_iterations_drawn(201); },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"NaN start", [](auto* r) { r->mutable_start()->set_x(std::nan("")); },
         grpc::StatusCode::INVALID_ARGUMENT},
        {"negative robot radius", [](auto* r) { r->set_robot_radius(-1); },
         grpc::StatusCode::INVALID_ARGUMENT},
        // Checked against the map on the worker (core's ResolveDpOptions).
        {"window over 15", [](auto* r) { r->set_window(16); }, grpc::StatusCode::INVALID_ARGUMENT},
        {"cell larger than the map", [](auto* r) { r->set_cell_size(1e6); },
         grpc::StatusCode::INVALID_ARGUMENT},
    }),
    [](const ::testing::TestParamInfo<BadRender>& info) {
      return ::dpnav::testing::ParamTestName(info.param.what);
    });

TEST_F(ServerRenderPathTest, StartOutsideTheMapIsAnOutcomeAndStillDrawn) {
  // The status table: START_OUTSIDE_MAP is a planning outcome (RPC OK), here
  // one per path, and the picture shows where the start is.
  v1::RenderPathRequest req = WallRequest();
  *req.mutable_start() = P(-50, 50);
  v1::RenderPathResponse resp;
  const grpc::Status s = Render(req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  ASSERT_EQ(resp.paths_size(), 3);
  for (const v1::RenderedPath& p : resp.paths()) {
    EXPECT_EQ(p.outcome(), v1::OUTCOME_START_OUTSIDE_MAP) << p.label();
    EXPECT_FALSE(p.message().empty());
    EXPECT_EQ(p.points(), 0u);
  }
  const ParsedSvg svg = ParseSvgText(resp.image());
  ASSERT_TRUE(svg.ok) << svg.error;
  EXPECT_EQ(svg.Count("path"), 0u);
  EXPECT_EQ(svg.Count("start"), 1u);
  EXPECT_NE(svg.text.find("START_OUTSIDE_MAP"), std::string::npos) << svg.text;
}

TEST_F(ServerRenderPathTest, ExpiredDeadlineIsDeadlineExceededAndCounted) {
  // A deadline already past when the call starts. (A deadline of a few
  // microseconds is not a test: gRPC rounds deadlines up to milliseconds, and
  // a small picture on loopback can be answered inside that.)
  v1::RenderPathResponse resp;
  const grpc::Status s = Render(WallRequest(), &resp, absl::Seconds(-1));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << s.error_message();
  // A served call is counted under its method, like the other RPCs.
  ASSERT_TRUE(Render(WallRequest(), &resp).ok());
  const std::string text = server_->metrics().Render();
  EXPECT_NE(text.find("method=\"RenderPath\""), std::string::npos);
}

TEST_F(ServerRenderPathTest, TheJobStopsOnTheCallsDeadlineOrCancel) {
  // The server's side of the deadline and cancel, on the cached map, without
  // the race between the client's timer and a fast answer.
  auto prepared = server_->registry().Acquire(wall_id_, std::nullopt);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  const StopCondition expired(absl::Now() - absl::Seconds(1), nullptr);
  v1::RenderPathResponse resp;
  grpc::Status s = RenderPathOnMap(**prepared, WallRequest(), expired, nullptr, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << s.error_message();
  EXPECT_FALSE(s.error_message().empty());
  EXPECT_TRUE(resp.image().empty());

  const StopCondition cancelled(absl::InfiniteFuture(), [] { return true; });
  resp.Clear();
  s = RenderPathOnMap(**prepared, WallRequest(), cancelled, nullptr, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::CANCELLED) << s.error_message();
  EXPECT_TRUE(resp.image().empty());

  resp.Clear();
  s = RenderPathOnMap(**prepared, WallRequest(), StopCondition(), nullptr, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_FALSE(resp.image().empty());
}

}  // namespace
}  // namespace dpnav::server::testing
