// RenderPath with min_clearance and clearance_weight over gRPC on a real
// server (loopback), checked against this file's own geometry: a 100 x 60
// world whose wall at x 45..55 has a narrow gap (y 28..32, clearance at most
// 2) and a wide hall (y 44..60, at most 8). The drawn dp_plus path is read
// back from the SVG (the frame recovered from an obstacle's rectangle) and
// must keep the clearance asked for outside the drawn fallback stretches
// (polyline.narrow), its least clearance computed here (exact segment-box
// distances) must be the RenderedPath's, the passages counted must be the
// stretches drawn, each keeping less than the target; the dial's target must
// be w times the greatest clearance along the drawn skeleton path (sampled
// here), and PlanPath must answer the same path and target. Bad values are
// INVALID_ARGUMENT with a message naming the field.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"
#include "tests/testing/svg_check.h"

namespace dpnav::server::testing {
namespace {

using Attrs = std::map<std::string, std::string>;

struct Pt {
  double x, y;
};
struct Rect {
  double x0, y0, x1, y1;
};

constexpr double kWidth = 100, kHeight = 60;
constexpr Rect kBoxes[] = {{45, 0, 55, 28}, {45, 32, 55, 44}};
// Two decimals of a pixel at 10 px per world unit, plus rounding of both ends.
constexpr double kTol = 0.01;

v1::Map GapHallMap() {
  v1::Map m;
  m.set_name("gap-hall");
  v1::RectWorld* w = m.mutable_rect_world();
  w->set_width(kWidth);
  w->set_height(kHeight);
  for (const Rect& b : kBoxes) {
    v1::Rectangle* r = w->add_obstacles();
    r->set_min_x(b.x0);
    r->set_min_y(b.y0);
    r->set_max_x(b.x1);
    r->set_max_y(b.y1);
  }
  return m;
}

double BoxDistance(const Rect& b, Pt p) {
  const double dx = std::max({b.x0 - p.x, 0.0, p.x - b.x1});
  const double dy = std::max({b.y0 - p.y, 0.0, p.y - b.y1});
  return std::hypot(dx, dy);
}

// The distance from p to the boxes and the border (0 on or inside them).
double Clearance(Pt p) {
  double best = std::min({p.x, kWidth - p.x, p.y, kHeight - p.y});
  for (const Rect& b : kBoxes) best = std::min(best, BoxDistance(b, p));
  return std::max(best, 0.0);
}

// Inside a box or off the plane (beyond the picture's rounding).
bool Blocked(Pt p) {
  if (p.x < -kTol || p.x > kWidth + kTol || p.y < -kTol || p.y > kHeight + kTol) return true;
  for (const Rect& b : kBoxes) {
    if (p.x > b.x0 + kTol && p.x < b.x1 - kTol && p.y > b.y0 + kTol && p.y < b.y1 - kTol) {
      return true;
    }
  }
  return false;
}

double PointSegment(Pt c, Pt a, Pt b) {
  const double vx = b.x - a.x, vy = b.y - a.y, len2 = vx * vx + vy * vy;
  double t = len2 == 0 ? 0 : ((c.x - a.x) * vx + (c.y - a.y) * vy) / len2;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(a.x + t * vx - c.x, a.y + t * vy - c.y);
}

// Exact for a segment that enters no box: the least distance to a box is at
// an end of the segment or at a corner of the box; to the border at an end.
double SegmentClearance(Pt a, Pt b) {
  double best = std::min(Clearance(a), Clearance(b));
  for (const Rect& r : kBoxes) {
    for (Pt c : {Pt{r.x0, r.y0}, Pt{r.x0, r.y1}, Pt{r.x1, r.y0}, Pt{r.x1, r.y1}}) {
      best = std::min(best, PointSegment(c, a, b));
    }
  }
  return best;
}

double PathClearance(const std::vector<Pt>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    best = std::min(best, SegmentClearance(path[k], path[k + 1]));
  }
  return best;
}

double Num(const std::string& text) {
  double v = 0;
  EXPECT_TRUE(absl::SimpleAtod(text, &v)) << "'" << text << "'";
  return v;
}

// World <-> picture from the first obstacle's rectangle (y up).
struct Frame {
  double scale = 0, ox = 0, oy = 0;  // px = ox + scale * x, py = oy - scale * y.
  Pt ToWorld(double px, double py) const { return {(px - ox) / scale, (oy - py) / scale}; }
};

Frame FrameFrom(const dpnav::testing::ParsedSvg& svg) {
  const Attrs& r = svg.by_class.at("obstacle").at(0);
  Frame f;
  f.scale = Num(r.at("width")) / (kBoxes[0].x1 - kBoxes[0].x0);
  f.ox = Num(r.at("x")) - f.scale * kBoxes[0].x0;
  f.oy = Num(r.at("y")) + f.scale * kBoxes[0].y1;
  return f;
}

std::vector<Pt> Points(const Frame& f, const std::string& text) {
  std::vector<double> v;
  for (absl::string_view t : absl::StrSplit(text, absl::ByAnyChar(" ,"), absl::SkipEmpty())) {
    v.push_back(Num(std::string(t)));
  }
  std::vector<Pt> out;
  for (size_t k = 0; k + 1 < v.size(); k += 2) out.push_back(f.ToWorld(v[k], v[k + 1]));
  return out;
}

struct Drawn {
  v1::RenderPathResponse response;
  const v1::RenderedPath* dp_plus = nullptr;
  std::vector<Pt> path, skeleton;
  std::vector<std::vector<Pt>> narrow;
};

Drawn Render(v1::PathPlanner::Stub& stub, const v1::RenderPathRequest& req) {
  Drawn d;
  auto ctx = Ctx();
  const grpc::Status s = stub.RenderPath(ctx.get(), req, &d.response);
  EXPECT_TRUE(s.ok()) << s.error_message();
  if (!s.ok()) return d;
  const dpnav::testing::ParsedSvg svg = dpnav::testing::ParseSvgText(d.response.image());
  EXPECT_TRUE(svg.ok) << svg.error;
  if (!svg.ok) return d;
  const Frame f = FrameFrom(svg);
  for (const Attrs& p : svg.by_class.at("path")) {
    if (p.at("data-label") == "dp_plus") d.path = Points(f, p.at("points"));
    if (p.at("data-label") == "skeleton (initial)") d.skeleton = Points(f, p.at("points"));
  }
  if (svg.by_class.count("narrow")) {
    for (const Attrs& n : svg.by_class.at("narrow")) {
      EXPECT_EQ(n.at("data-label"), "dp_plus");
      d.narrow.push_back(Points(f, n.at("points")));
    }
  }
  for (const v1::RenderedPath& p : d.response.paths()) {
    if (p.planner() == v1::PLANNER_DP_PLUS) d.dp_plus = &p;
  }
  return d;
}

bool Near(Pt a, Pt b) { return std::hypot(a.x - b.x, a.y - b.y) <= kTol; }

// Which segments of the path the drawn stretches cover (each stretch is a
// run of the path's vertices).
std::vector<bool> InPassage(const Drawn& d) {
  std::vector<bool> in(d.path.size(), false);
  for (std::vector<Pt> s : d.narrow) {
    if (s.size() == 2 && Near(s[0], s[1])) s.pop_back();  // A one-vertex passage.
    bool found = false;
    for (size_t i = 0; i + s.size() <= d.path.size() && !found; ++i) {
      bool all = true;
      for (size_t k = 0; k < s.size() && all; ++k) all = Near(d.path[i + k], s[k]);
      if (!all) continue;
      found = true;
      for (size_t k = 0; k + 1 < s.size(); ++k) in[i + k] = true;
    }
    EXPECT_TRUE(found) << "a drawn stretch that is not a run of the path";
  }
  return in;
}

// The checks both fields share, for the target `c`.
void ExpectKeepsClearance(const Drawn& d, double c) {
  ASSERT_NE(d.dp_plus, nullptr);
  ASSERT_EQ(d.dp_plus->outcome(), v1::OUTCOME_OK) << d.dp_plus->message();
  ASSERT_GE(d.path.size(), 2u);
  EXPECT_TRUE(Near(d.path.front(), {10, 30}));
  EXPECT_TRUE(Near(d.path.back(), {90, 30}));
  EXPECT_EQ(d.dp_plus->points(), d.path.size());
  EXPECT_NEAR(d.dp_plus->clearance_target(), c, 1e-9);
  EXPECT_EQ(d.dp_plus->clearance_fallbacks(), d.narrow.size());
  const std::vector<bool> in = InPassage(d);
  for (size_t k = 0; k + 1 < d.path.size(); ++k) {
    for (int i = 0; i <= 200; ++i) {  // Nowhere inside a box or off the plane.
      const double t = i / 200.0;
      const Pt p{d.path[k].x + t * (d.path[k + 1].x - d.path[k].x),
                 d.path[k].y + t * (d.path[k + 1].y - d.path[k].y)};
      EXPECT_FALSE(Blocked(p)) << p.x << " " << p.y;
    }
    if (!in[k]) {
      EXPECT_GE(SegmentClearance(d.path[k], d.path[k + 1]), c - kTol) << k;
    }
  }
  for (const std::vector<Pt>& s : d.narrow) EXPECT_LT(PathClearance(s), c + kTol);
  EXPECT_NEAR(d.dp_plus->min_clearance(), PathClearance(d.path), kTol);
  for (const v1::RenderedPath& p : d.response.paths()) {
    if (p.planner() == v1::PLANNER_SKELETON) {
      EXPECT_EQ(p.clearance_target(), 0);
    }
  }
}

v1::RenderPathRequest Request(const std::string& id) {
  v1::RenderPathRequest req;
  req.set_map_id(id);
  *req.mutable_start() = P(10, 30);
  *req.mutable_goal() = P(90, 30);
  req.add_planners(v1::PLANNER_DP_PLUS);
  req.set_size_px(1000);  // 10 px per world unit.
  req.set_show_skeleton(false);
  return req;
}

TEST(ServerRenderClearance, MinClearanceIsKeptOutsideTheDrawnPassages) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, GapHallMap());
  // 3 fits through the hall (not the gap): no passage. 9 fits nowhere past
  // the wall (the hall keeps at most 8) but at start and goal (10).
  for (double c : {3.0, 9.0}) {
    v1::RenderPathRequest req = Request(id);
    req.set_min_clearance(c);
    const Drawn d = Render(*stub, req);
    ExpectKeepsClearance(d, c);
    if (c == 3.0) {
      EXPECT_TRUE(d.narrow.empty());
      EXPECT_GE(PathClearance(d.path), c - kTol);
      // Past the wall through the hall (above y 44 where it crosses x 50).
      bool crossed = false;
      for (size_t k = 0; k + 1 < d.path.size(); ++k) {
        const Pt a = d.path[k], b = d.path[k + 1];
        if ((a.x - 50) * (b.x - 50) > 0 || a.x == b.x) continue;
        crossed = true;
        EXPECT_GT(a.y + (b.y - a.y) * (50 - a.x) / (b.x - a.x), 44);
      }
      EXPECT_TRUE(crossed);
    } else {
      EXPECT_GE(d.narrow.size(), 1u);
    }
  }
}

TEST(ServerRenderClearance, WeightKeepsItsTargetAndAgreesWithPlanPath) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, GapHallMap());
  constexpr double kWeight = 0.5;
  v1::RenderPathRequest req = Request(id);
  req.set_clearance_weight(kWeight);
  const Drawn d = Render(*stub, req);
  ASSERT_NE(d.dp_plus, nullptr);
  const double target = d.dp_plus->clearance_target();
  ExpectKeepsClearance(d, target);
  // The target: w times the greatest clearance along the skeleton path,
  // sampled here far finer than the server's 512 samples (whose own greatest
  // is within half its spacing below the true one).
  ASSERT_GE(d.skeleton.size(), 2u);
  double widest = 0, length = 0;
  for (size_t k = 0; k + 1 < d.skeleton.size(); ++k) {
    const Pt a = d.skeleton[k], b = d.skeleton[k + 1];
    length += std::hypot(b.x - a.x, b.y - a.y);
    for (int i = 0; i <= 1000; ++i) {
      widest =
          std::max(widest, Clearance({a.x + (b.x - a.x) * i / 1000, a.y + (b.y - a.y) * i / 1000}));
    }
  }
  EXPECT_GT(target, 0);
  EXPECT_LE(target, kWeight * widest + kTol);
  EXPECT_GE(target, kWeight * (widest - length / 1024) - kTol);

  // PlanPath, asked the same, answers the path drawn and the same target.
  v1::PlanPathRequest plan = PlanRequest(id, P(10, 30), P(90, 30), v1::PLANNER_DP_PLUS);
  plan.set_clearance_weight(kWeight);
  v1::PlanPathResponse answer;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPath(ctx.get(), plan, &answer);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_DOUBLE_EQ(answer.clearance_target(), target);
  EXPECT_EQ(static_cast<uint32_t>(answer.clearance_fallbacks_size()),
            d.dp_plus->clearance_fallbacks());
  ASSERT_EQ(static_cast<size_t>(answer.path_size()), d.path.size());
  for (int k = 0; k < answer.path_size(); ++k) {
    EXPECT_TRUE(Near({answer.path(k).x(), answer.path(k).y()}, d.path[k])) << k;
  }
}

TEST(ServerRenderClearance, BadClearanceFieldsAreInvalidArgument) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, GapHallMap());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 7; ++k) {
    v1::RenderPathRequest req = Request(id);
    if (k == 0) req.set_min_clearance(nan);
    if (k == 1) req.set_min_clearance(-1);
    if (k == 2) req.set_min_clearance(inf);
    if (k == 3) req.set_clearance_weight(1.5);
    if (k == 4) req.set_clearance_weight(nan);
    if (k == 5) req.set_clearance_weight(-0.5);
    if (k == 6) {
      req.set_min_clearance(2);
      req.set_clearance_weight(0.5);
    }
    v1::RenderPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub->RenderPath(ctx.get(), req, &resp);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << k;
    const bool names_field = s.error_message().find("min_clearance") != std::string::npos ||
                             s.error_message().find("clearance_weight") != std::string::npos;
    EXPECT_TRUE(names_field) << k << ": " << s.error_message();
  }
}

}  // namespace
}  // namespace dpnav::server::testing
