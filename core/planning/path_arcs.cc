#include "core/planning/path_arcs.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "absl/container/flat_hash_map.h"
#include "core/planning/internal/arc_collision.h"

namespace dpnav {
namespace {

using planning_internal::ArcFreeTest;

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2 * kPi;

Vec2 Dir(double a) { return Vec2(std::cos(a), std::sin(a)); }
Vec2 Left(const Vec2& d) { return Vec2(-d.y(), d.x()); }
double Angle(const Vec2& d) { return std::atan2(d.y(), d.x()); }

// One element of the driven curve: a circle driven counter-clockwise (s = +1)
// or clockwise (s = -1), or a point (r = 0).
struct Node {
  enum Kind { kStart, kCorner, kGoal };
  Kind kind = kCorner;
  Vec2 c{0, 0};
  double r = 0;
  int s = 1;
  int first = 0, last = 0;  // Input vertices.
  double turn = 0;          // Corners: the polyline's turn, radians.
};

struct Tangent {
  bool ok = false;
  Vec2 a{0, 0}, b{0, 0};  // Leaves the first node at a, meets the second at b.
  double dir = 0;
};

// The common tangent leaving x and entering y with both turn senses kept:
// with d the direction and n its left normal, a = cx - sx rx n and
// b = cy - sy ry n, so (cy - cx) . n = sy ry - sx rx.
Tangent CommonTangent(const Node& x, const Node& y) {
  const Vec2 d = y.c - x.c;
  const double k = y.s * y.r - x.s * x.r;
  const double m = d.norm();
  Tangent t;
  if (m == 0 && k == 0) {  // Two points at one place.
    t.ok = true;
    t.a = t.b = x.c;
    return t;
  }
  if (m == 0 || std::abs(k) > m) return t;
  t.dir = Angle(d) - std::asin(std::clamp(k / m, -1.0, 1.0));
  const Vec2 n = Left(Dir(t.dir));
  t.a = x.c - x.s * x.r * n;
  t.b = y.c - y.s * y.r * n;
  t.ok = true;
  return t;
}

// How far the node's circle turns from heading `in` to heading `out`, in its
// sense, in [0, 2 pi).
double Sweep(const Node& node, double in, double out) {
  double s = std::fmod(node.s * (out - in), kTwoPi);
  if (s < 0) s += kTwoPi;
  if (s > kTwoPi - 1e-12) s = 0;
  return s;
}

struct Fitter {
  const Polyline& v;  // Deduplicated input.
  const ArcOptions& opt;
  const CollisionChecker& checker;
  ArcFreeTest arc_test;
  double hair;                 // How far arcs pass outside the corners.
  std::vector<int> turn_sign;  // Per vertex: +1 left, -1 right, 0 none.
  std::vector<double> turn;    // Per vertex: the turn angle.
  // Per corner: 0 may merge with neighbours, 1 alone, 2 sharp. Start and
  // goal: 0 preferred side, 1 the other, 2 heading dropped.
  std::vector<int> state;
  int start_state = 0, goal_state = 0;
  absl::flat_hash_map<std::array<double, 5>, bool> memo;

  bool HasStartHeading() const { return std::isfinite(opt.start_heading); }
  bool HasGoalHeading() const { return std::isfinite(opt.goal_heading) && v.size() > 1; }
  double Rho() const { return opt.turning_radius - hair; }

  Node HeadingNode(Node::Kind kind, const Vec2& at, double heading, int side) const {
    Node n;
    n.kind = kind;
    n.s = side;
    n.r = opt.turning_radius;
    n.c = at + side * opt.turning_radius * Left(Dir(heading));
    n.first = n.last = kind == Node::kStart ? 0 : static_cast<int>(v.size()) - 1;
    return n;
  }
  Node PointNode(Node::Kind kind, int vertex) const {
    Node n;
    n.kind = kind;
    n.c = v[vertex];
    n.first = n.last = vertex;
    return n;
  }

  bool RunCircle(int first, int last, Node* out) const;
  std::vector<Node> Nodes() const;
  bool Mergeable(int first, int prev, int next, double total) const;
};

// The circle of radius R holding corners first..last (one turn sense) inside
// it by `hair`, pushed as far into the turn as it goes along the bisector of
// the run's incoming and outgoing directions.
bool Fitter::RunCircle(int first, int last, Node* out) const {
  const Vec2 u = (v[first] - v[first - 1]).normalized();
  const Vec2 w = (v[last + 1] - v[last]).normalized();
  const int s = turn_sign[first];
  const Vec2 sum = Left(u) + Left(w);
  if (sum.norm() < 1e-9) return false;
  const Vec2 n = s * sum.normalized();
  Vec2 q = v[first];
  if (last != first) {
    const double cr = u.x() * w.y() - u.y() * w.x();
    if (std::abs(cr) < 1e-9) return false;
    const Vec2 e = v[last] - v[first];
    q = v[first] + (e.x() * w.y() - e.y() * w.x()) / cr * u;
  }
  const double rho = Rho();
  double lo = -1e300, hi = 1e300;
  for (int k = first; k <= last; ++k) {
    if (turn_sign[k] == 0) continue;
    const Vec2 wk = q - v[k];
    const double b = wk.dot(n);
    const double disc = b * b - wk.squaredNorm() + rho * rho;
    if (disc < 0) return false;
    lo = std::max(lo, -b - std::sqrt(disc));
    hi = std::min(hi, -b + std::sqrt(disc));
  }
  if (hi < lo) return false;
  out->kind = Node::kCorner;
  out->c = q + hi * n;
  out->r = opt.turning_radius;
  out->s = s;
  out->first = first;
  out->last = last;
  return true;
}

bool Fitter::Mergeable(int first, int prev, int next, double total) const {
  if (state[first] != 0 || state[next] != 0 || turn_sign[next] != turn_sign[first]) return false;
  if ((v[next] - v[prev]).norm() >= 2 * Rho()) return false;
  return total + turn[next] < kPi - 1e-3;
}

std::vector<Node> Fitter::Nodes() const {
  const int n = static_cast<int>(v.size());
  std::vector<Node> nodes;
  const int start_side =
      Left(Dir(opt.start_heading)).dot(v[std::min(1, n - 1)] - v[0]) >= 0 ? 1 : -1;
  if (HasStartHeading() && start_state < 2) {
    nodes.push_back(HeadingNode(Node::kStart, v[0], opt.start_heading,
                                start_state == 0 ? start_side : -start_side));
  } else {
    nodes.push_back(PointNode(Node::kStart, 0));
  }
  for (int k = 1; k + 1 < n; ++k) {
    if (turn_sign[k] == 0) continue;
    if (state[k] == 2) {
      nodes.push_back(PointNode(Node::kCorner, k));
      continue;
    }
    int last = k;
    double total = turn[k];
    for (int j = k + 1; j + 1 < n; ++j) {
      if (turn_sign[j] == 0) continue;
      if (!Mergeable(k, last, j, total)) break;
      Node probe;
      if (!RunCircle(k, j, &probe)) break;
      last = j;
      total += turn[j];
    }
    Node node;
    if (!RunCircle(k, last, &node)) node = PointNode(Node::kCorner, k), last = k;
    node.turn = total;
    nodes.push_back(node);
    k = last;
  }
  if (n > 1) {
    const int goal_side = Left(Dir(opt.goal_heading)).dot(v[n - 2] - v[n - 1]) >= 0 ? 1 : -1;
    if (HasGoalHeading() && goal_state < 2) {
      nodes.push_back(HeadingNode(Node::kGoal, v[n - 1], opt.goal_heading,
                                  goal_state == 0 ? goal_side : -goal_side));
    } else {
      nodes.push_back(PointNode(Node::kGoal, n - 1));
    }
  }
  return nodes;
}

// The driven curve for `nodes`, and which node to demote when a piece of it
// is not free (-1: all free).
struct Curve {
  std::vector<PathArc> arcs;  // One per node.
  std::vector<Tangent> legs;  // legs[k] joins nodes k and k + 1.
  int blame = -1;
};

int BlameLeg(const std::vector<Node>& nodes, int k) {
  for (int i : {k + 1, k}) {
    if (nodes[i].kind == Node::kCorner && nodes[i].r > 0) return i;
  }
  for (int i : {k + 1, k}) {
    if (nodes[i].r > 0) return i;
  }
  return -2;  // Both ends points: the input segment itself is blocked.
}

absl::StatusOr<bool> PieceFree(Fitter& f, const PathArc& arc) {
  if (arc.radius == 0) return true;
  const std::array<double, 5> key = {arc.centre.x(), arc.centre.y(), arc.radius, arc.start_angle,
                                     arc.sweep};
  if (auto it = f.memo.find(key); it != f.memo.end()) return it->second;
  auto free = f.arc_test.Free(arc);
  if (!free.ok()) return free.status();
  f.memo[key] = *free;
  return *free;
}

absl::StatusOr<Curve> Trace(Fitter& f, const std::vector<Node>& nodes) {
  Curve c;
  for (size_t k = 0; k + 1 < nodes.size(); ++k)
    c.legs.push_back(CommonTangent(nodes[k], nodes[k + 1]));
  for (size_t k = 0; k < nodes.size(); ++k) {
    const Node& nd = nodes[k];
    PathArc arc;
    arc.centre = nd.c;
    arc.radius = nd.r;
    arc.first_vertex = nd.first;
    arc.last_vertex = nd.last;
    if (nd.r > 0) {
      const bool in_ok = k == 0 || c.legs[k - 1].ok;
      const bool out_ok = k + 1 == nodes.size() || c.legs[k].ok;
      if (!in_ok || !out_ok) {
        c.blame = BlameLeg(nodes, in_ok ? static_cast<int>(k) : static_cast<int>(k) - 1);
        return c;
      }
      const double in = k == 0 ? f.opt.start_heading : c.legs[k - 1].dir;
      const double out = k + 1 == nodes.size() ? f.opt.goal_heading : c.legs[k].dir;
      const Vec2 entry = k == 0 ? f.v.front() : c.legs[k - 1].b;
      arc.start_angle = Angle(entry - nd.c);
      const double sweep = Sweep(nd, in, out);
      if (nd.kind == Node::kCorner && sweep > nd.turn + kPi / 2) {
        c.blame = static_cast<int>(k);
        return c;
      }
      arc.sweep = nd.s * sweep;
    }
    c.arcs.push_back(arc);
  }
  for (size_t k = 0; k < nodes.size(); ++k) {
    auto free = PieceFree(f, c.arcs[k]);
    if (!free.ok()) return free.status();
    if (!*free) {
      c.blame = static_cast<int>(k);
      return c;
    }
    if (k + 1 < nodes.size() && !f.checker.SegmentFree(c.legs[k].a, c.legs[k].b)) {
      c.blame = BlameLeg(nodes, static_cast<int>(k));
      return c;
    }
  }
  return c;
}

void Demote(Fitter& f, const Node& node) {
  if (node.kind == Node::kStart) {
    ++f.start_state;
  } else if (node.kind == Node::kGoal) {
    ++f.goal_state;
  } else if (node.first != node.last) {
    for (int k = node.first; k <= node.last; ++k) f.state[k] = std::max(f.state[k], 1);
  } else {
    f.state[node.first] = 2;
  }
}

Polyline Dedup(const Polyline& path) {
  Polyline out;
  for (const Vec2& p : path) {
    if (out.empty() || p != out.back()) out.push_back(p);
  }
  return out;
}

void Turns(Fitter& f) {
  const size_t n = f.v.size();
  f.turn_sign.assign(n, 0);
  f.turn.assign(n, 0);
  f.state.assign(n, 0);
  for (size_t k = 1; k + 1 < n; ++k) {
    const Vec2 u = (f.v[k] - f.v[k - 1]).normalized(), w = (f.v[k + 1] - f.v[k]).normalized();
    const double cr = u.x() * w.y() - u.y() * w.x();
    const double angle = std::atan2(cr, u.dot(w));
    if (std::abs(angle) < 1e-12) continue;
    f.turn[k] = std::abs(angle);
    f.turn_sign[k] = cr > 0 ? 1 : cr < 0 ? -1 : 1;
    if (std::abs(cr) < 1e-12) f.state[k] = 2;  // A reversal: no circle turns it.
  }
}

absl::Status CheckInput(const Polyline& path, const ArcOptions& o) {
  if (!std::isfinite(o.turning_radius) || o.turning_radius <= 0) {
    return absl::InvalidArgumentError("turning radius must be finite and > 0");
  }
  if (std::isinf(o.start_heading) || std::isinf(o.goal_heading)) {
    return absl::InvalidArgumentError("headings must be finite");
  }
  if (path.empty()) return absl::InvalidArgumentError("turning radius: empty path");
  for (const Vec2& p : path) {
    if (!IsFinite(p)) return absl::InvalidArgumentError("turning radius: path not finite");
  }
  return absl::OkStatus();
}

ArcPath Collect(const Polyline& v, const std::vector<Node>& nodes, const Curve& c,
                const Fitter& f) {
  ArcPath out;
  Vec2 at = v.front();
  for (size_t k = 0; k < nodes.size(); ++k) {
    const PathArc& arc = c.arcs[k];
    const bool is_end_point = nodes[k].r == 0 && nodes[k].kind != Node::kCorner;
    if (!is_end_point) {
      out.length += (arc.StartPoint() - at).norm() + arc.Length();
      out.arcs.push_back(arc);
      at = arc.EndPoint();
    }
    if (nodes[k].r == 0 && nodes[k].kind == Node::kCorner)
      out.kept_corners.push_back(nodes[k].first);
  }
  out.length += (v.back() - at).norm();
  out.start_heading_honoured = f.HasStartHeading() && nodes.front().r > 0;
  out.goal_heading_honoured = f.HasGoalHeading() && nodes.back().r > 0;
  return out;
}

}  // namespace

absl::StatusOr<ArcPath> FitArcs(const Map& map, const CollisionChecker& checker,
                                const Polyline& path, const ArcOptions& options) {
  if (absl::Status s = CheckInput(path, options); !s.ok()) return s;
  const Polyline v = Dedup(path);
  if (v.size() == 1) return ArcPath{};
  const Box bounds = MapBounds(map);
  const double scale = std::max({bounds.min.cwiseAbs().maxCoeff(), bounds.max.cwiseAbs().maxCoeff(),
                                 bounds.Width(), bounds.Height(), options.turning_radius});
  const double margin = 1e-9 * scale;
  Fitter f{v,
           options,
           checker,
           ArcFreeTest(map, margin, options.max_cells_scanned),
           std::min(400 * margin, options.turning_radius / 4),
           {},
           {},
           {},
           0,
           0,
           {}};
  Turns(f);
  // Every demotion raises one state (at most 2 per vertex): this ends.
  for (;;) {
    const std::vector<Node> nodes = f.Nodes();
    auto curve = Trace(f, nodes);
    if (!curve.ok()) return curve.status();
    if (curve->blame == -1) return Collect(v, nodes, *curve, f);
    if (curve->blame == -2) {
      return absl::FailedPreconditionError("turning radius: the path itself is not free");
    }
    Demote(f, nodes[curve->blame]);
  }
}

Polyline SampleArcPath(const Polyline& path, const ArcPath& arcs, double step) {
  Polyline out;
  if (path.empty()) return out;
  if (!(step > 0)) step = INFINITY;
  out.push_back(path.front());
  for (const PathArc& a : arcs.arcs) {
    const int pieces =
        a.radius > 0 ? std::max(1, static_cast<int>(std::ceil(a.Length() / step))) : 0;
    for (int i = 0; i <= pieces; ++i)
      out.push_back(a.PointAt(a.start_angle + a.sweep * i / std::max(1, pieces)));
  }
  out.push_back(path.back());
  return out;
}

}  // namespace dpnav
