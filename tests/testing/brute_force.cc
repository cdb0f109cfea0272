#include "testing/brute_force.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <variant>
#include <vector>

#include "absl/strings/str_cat.h"

namespace dpnav::testing {
namespace {

// ---------------------------------------------------------------------------
// Exact arithmetic (error-free transformations; no overflow or underflow for
// the coordinates tests use).

void TwoSum(double a, double b, double* s, double* e) {
  *s = a + b;
  const double bv = *s - a;
  const double av = *s - bv;
  *e = (a - av) + (b - bv);
}

// Adds x to a non-overlapping expansion (increasing magnitude), exactly.
void Grow(std::vector<double>* e, double x) {
  double q = x;
  std::vector<double> out;
  out.reserve(e->size() + 1);
  for (double h : *e) {
    double s, err;
    TwoSum(q, h, &s, &err);
    if (err != 0) out.push_back(err);
    q = s;
  }
  if (q != 0) out.push_back(q);
  *e = std::move(out);
}

void AddProduct(std::vector<double>* e, double a, double b) {
  const double p = a * b;
  const double err = std::fma(a, b, -p);
  Grow(e, err);
  Grow(e, p);
}

std::string Pt(const Vec2& p) { return absl::StrCat("(", p.x(), ", ", p.y(), ")"); }

// The closed segment [a, b] meets the open box (lo, hi) (non-degenerate).
bool SegmentMeetsOpenBox(const Vec2& a, const Vec2& b, const Vec2& lo, const Vec2& hi) {
  if (std::max(a.x(), b.x()) <= lo.x() || std::min(a.x(), b.x()) >= hi.x() ||
      std::max(a.y(), b.y()) <= lo.y() || std::min(a.y(), b.y()) >= hi.y()) {
    return false;
  }
  if (a == b) return true;  // Inside both open slabs.
  // Separating axis along the segment's normal: all corners on one closed side.
  const Vec2 corners[4] = {lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())};
  bool pos = false, neg = false;
  for (const Vec2& c : corners) {
    const int o = ExactOrientation(a, b, c);
    pos = pos || o > 0;
    neg = neg || o < 0;
  }
  return pos && neg;
}

bool OnSegment(const Vec2& a, const Vec2& b, const Vec2& v) {
  return ExactOrientation(a, b, v) == 0 && std::min(a.x(), b.x()) <= v.x() &&
         v.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= v.y() &&
         v.y() <= std::max(a.y(), b.y());
}

// The closed segment [a, b] (a != b) meets the relative interior of the
// axis-aligned segment [e0, e1] (e0 != e1).
bool MeetsOpenEdge(const Vec2& a, const Vec2& b, const Vec2& e0, const Vec2& e1) {
  const int o1 = ExactOrientation(a, b, e0), o2 = ExactOrientation(a, b, e1);
  if (o1 == 0 && o2 == 0) {
    const int k = e0.x() != e1.x() ? 0 : 1;
    const double elo = std::min(e0[k], e1[k]), ehi = std::max(e0[k], e1[k]);
    return std::max(a[k], b[k]) > elo && std::min(a[k], b[k]) < ehi;
  }
  if (o1 * o2 >= 0) return false;
  return ExactOrientation(e0, e1, a) * ExactOrientation(e0, e1, b) <= 0;
}

// ---------------------------------------------------------------------------
// Both kinds of map as a lattice of lines: cell (i, j) is the closed box
// [xs[i], xs[i+1]] x [ys[j], ys[j+1]], blocked or not; cells beyond the
// lines (the map's outside) are blocked. A grid's lines are its cell lines
// (origin + k * resolution, as OccupancyGrid::CellBox). A rectangle world's
// lines are the map's border and every box edge inside it (coordinate
// compression): no box edge crosses a cell, so each cell lies inside a box or
// its interior misses all boxes, and the union of the closed boxes and the
// outside is exactly the union of the blocked cells. One rule then serves
// both: a point on a line is blocked when the cells on both sides are, a
// vertex when all four cells around it are or two diagonal ones alone are.

struct Lattice {
  std::vector<double> xs, ys;
  std::vector<uint8_t> cells;  // (xs.size() - 1) * (ys.size() - 1), row-major.
  int nx() const { return static_cast<int>(xs.size()) - 1; }
  int ny() const { return static_cast<int>(ys.size()) - 1; }
  bool Blocked(int i, int j) const {
    return i < 0 || j < 0 || i >= nx() || j >= ny() ||
           cells[static_cast<size_t>(j) * nx() + i] != 0;
  }
  Vec2 Vertex(int i, int j) const { return Vec2(xs[i], ys[j]); }
};

Lattice GridLattice(const OccupancyGrid& g) {
  Lattice l;
  for (int k = 0; k <= g.width; ++k) l.xs.push_back(g.origin.x() + k * g.resolution);
  for (int k = 0; k <= g.height; ++k) l.ys.push_back(g.origin.y() + k * g.resolution);
  l.cells = g.blocked;
  return l;
}

Lattice RectLattice(const RectWorld& w) {
  Lattice l;
  const double x0 = w.origin.x(), x1 = w.origin.x() + w.width;
  const double y0 = w.origin.y(), y1 = w.origin.y() + w.height;
  l.xs = {x0, x1};
  l.ys = {y0, y1};
  for (const Box& b : w.obstacles) {
    for (double x : {b.min.x(), b.max.x()}) {
      if (x0 < x && x < x1) l.xs.push_back(x);
    }
    for (double y : {b.min.y(), b.max.y()}) {
      if (y0 < y && y < y1) l.ys.push_back(y);
    }
  }
  for (auto* v : {&l.xs, &l.ys}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  l.cells.assign(static_cast<size_t>(l.nx()) * l.ny(), 0);
  // The first line index >= v (clamped into the lattice).
  auto line_at = [](const std::vector<double>& v, double c) {
    return static_cast<int>(std::lower_bound(v.begin(), v.end(), c) - v.begin());
  };
  for (const Box& b : w.obstacles) {
    if (!(b.max.x() > b.min.x() && b.max.y() > b.min.y())) continue;  // No interior.
    const int i0 = line_at(l.xs, b.min.x()), i1 = line_at(l.xs, b.max.x());
    const int j0 = line_at(l.ys, b.min.y()), j1 = line_at(l.ys, b.max.y());
    // Cells i0 .. i1 - 1 lie within [min.x, max.x] (max.x beyond the map: all).
    for (int j = j0; j < std::min(j1, l.ny()); ++j)
      for (int i = i0; i < std::min(i1, l.nx()); ++i)
        l.cells[static_cast<size_t>(j) * l.nx() + i] = 1;
  }
  return l;
}

Lattice MakeLattice(const Map& map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) return RectLattice(*w);
  return GridLattice(std::get<OccupancyGrid>(map));
}

// Where v lies among the lines: on line *k, or strictly between *k and *k + 1
// (v within [lines.front(), lines.back()]).
void LocateOn(const std::vector<double>& lines, double v, int* k, bool* on) {
  const auto it = std::lower_bound(lines.begin(), lines.end(), v);
  if (it != lines.end() && *it == v) {
    *k = static_cast<int>(it - lines.begin());
    *on = true;
  } else {
    *k = static_cast<int>(it - lines.begin()) - 1;
    *on = false;
  }
}

bool LatticeVertexFree(const Lattice& l, int i, int j) {
  const bool sw = l.Blocked(i - 1, j - 1), se = l.Blocked(i, j - 1);
  const bool nw = l.Blocked(i - 1, j), ne = l.Blocked(i, j);
  if (sw && se && nw && ne) return false;
  if (sw && ne && !se && !nw) return false;
  if (se && nw && !sw && !ne) return false;
  return true;
}

bool LatticePointFree(const Lattice& l, const Vec2& p) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
  if (!(p.x() >= l.xs.front() && p.x() <= l.xs.back() && p.y() >= l.ys.front() &&
        p.y() <= l.ys.back())) {
    return false;
  }
  int i, j;
  bool on_x, on_y;
  LocateOn(l.xs, p.x(), &i, &on_x);
  LocateOn(l.ys, p.y(), &j, &on_y);
  if (on_x && on_y) return LatticeVertexFree(l, i, j);
  if (on_x) return !(l.Blocked(i - 1, j) && l.Blocked(i, j));
  if (on_y) return !(l.Blocked(i, j - 1) && l.Blocked(i, j));
  return !l.Blocked(i, j);
}

bool LatticeSegmentFree(const Lattice& l, const Vec2& a, const Vec2& b) {
  if (!LatticePointFree(l, a) || !LatticePointFree(l, b)) return false;
  if (a == b) return true;
  const double minx = std::min(a.x(), b.x()), maxx = std::max(a.x(), b.x());
  const double miny = std::min(a.y(), b.y()), maxy = std::max(a.y(), b.y());
  // Slack for the rounded y-range of the segment within a column; the exact
  // tests below decide.
  const double slack = 1e-9 * (std::abs(l.ys.front()) + std::abs(l.ys.back()) + 1);
  auto cell_index = [](const std::vector<double>& v, double c) {
    return static_cast<int>(std::upper_bound(v.begin(), v.end(), c) - v.begin()) - 1;
  };
  const int i0 = std::max(0, cell_index(l.xs, minx) - 1);
  const int i1 = std::min(l.nx() - 1, cell_index(l.xs, maxx) + 1);
  auto meets_cell_features = [&](int i, int j) {
    const Vec2 lo = l.Vertex(i, j), hi = l.Vertex(i + 1, j + 1);
    if (l.Blocked(i, j)) {
      if (SegmentMeetsOpenBox(a, b, lo, hi)) return true;
      // The cell's sides shared with another blocked cell (or the outside).
      if (l.Blocked(i - 1, j) && MeetsOpenEdge(a, b, lo, Vec2(lo.x(), hi.y()))) return true;
      if (l.Blocked(i + 1, j) && MeetsOpenEdge(a, b, Vec2(hi.x(), lo.y()), hi)) return true;
      if (l.Blocked(i, j - 1) && MeetsOpenEdge(a, b, lo, Vec2(hi.x(), lo.y()))) return true;
      if (l.Blocked(i, j + 1) && MeetsOpenEdge(a, b, Vec2(lo.x(), hi.y()), hi)) return true;
    }
    for (int di = 0; di <= 1; ++di) {
      for (int dj = 0; dj <= 1; ++dj) {
        if (!LatticeVertexFree(l, i + di, j + dj) && OnSegment(a, b, l.Vertex(i + di, j + dj))) {
          return true;
        }
      }
    }
    return false;
  };
  for (int i = i0; i <= i1; ++i) {
    double ylo = miny, yhi = maxy;
    if (a.x() != b.x()) {
      const double x0 = std::max(l.xs[i], minx), x1 = std::min(l.xs[i + 1], maxx);
      if (x0 > x1) continue;
      const double slope = (b.y() - a.y()) / (b.x() - a.x());
      const double y0 = a.y() + (x0 - a.x()) * slope, y1 = a.y() + (x1 - a.x()) * slope;
      ylo = std::max(miny, std::min(y0, y1));
      yhi = std::min(maxy, std::max(y0, y1));
    }
    const int j0 = std::max(0, cell_index(l.ys, ylo - slack) - 1);
    const int j1 = std::min(l.ny() - 1, cell_index(l.ys, yhi + slack) + 1);
    for (int j = j0; j <= j1; ++j) {
      if (meets_cell_features(i, j)) return false;
    }
  }
  return true;
}

// Grids. Lattice line k lies at origin + k * resolution (as OccupancyGrid::CellBox).

double LineX(const OccupancyGrid& g, int k) { return g.origin.x() + k * g.resolution; }
double LineY(const OccupancyGrid& g, int k) { return g.origin.y() + k * g.resolution; }

// Where v lies among the lattice lines line(k): on line *k, or strictly
// between line(*k) and line(*k + 1).
template <typename LineFn>
void Locate(double v, double origin, double res, LineFn line, int* k, bool* on) {
  const int guess = static_cast<int>(std::floor((v - origin) / res));
  for (int c = guess - 3; c <= guess + 3; ++c) {
    if (line(c) == v) {
      *k = c;
      *on = true;
      return;
    }
  }
  for (int c = guess - 3; c <= guess + 3; ++c) {
    if (line(c) < v && v < line(c + 1)) {
      *k = c;
      *on = false;
      return;
    }
  }
  *k = guess;  // Unreachable for sane resolutions.
  *on = false;
}

bool GridPointFree(const OccupancyGrid& g, const Vec2& p) {
  return LatticePointFree(GridLattice(g), p);
}

}  // namespace

int ExactOrientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  // (b - a) x (c - a) = bx cy - bx ay - ax cy - by cx + by ax + ay cx.
  std::vector<double> e;
  e.reserve(16);
  AddProduct(&e, b.x(), c.y());
  AddProduct(&e, -b.x(), a.y());
  AddProduct(&e, -a.x(), c.y());
  AddProduct(&e, -b.y(), c.x());
  AddProduct(&e, b.y(), a.x());
  AddProduct(&e, a.y(), c.x());
  for (auto it = e.rbegin(); it != e.rend(); ++it) {
    if (*it > 0) return 1;
    if (*it < 0) return -1;
  }
  return 0;
}

bool BrutePointFree(const Map& map, const Vec2& p) { return LatticePointFree(MakeLattice(map), p); }

bool BruteSegmentFree(const Map& map, const Vec2& a, const Vec2& b) {
  return LatticeSegmentFree(MakeLattice(map), a, b);
}

absl::Status IsValidPath(const Map& map, const Polyline& path) {
  if (path.empty()) return absl::FailedPreconditionError("empty path");
  const Lattice lattice = MakeLattice(map);
  for (size_t k = 0; k < path.size(); ++k) {
    if (!LatticePointFree(lattice, path[k])) {
      return absl::FailedPreconditionError(
          absl::StrCat("point ", k, " ", Pt(path[k]), " is not free"));
    }
  }
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (!LatticeSegmentFree(lattice, path[k], path[k + 1])) {
      return absl::FailedPreconditionError(
          absl::StrCat("segment ", k, " ", Pt(path[k]), " -> ", Pt(path[k + 1]), " is not free"));
    }
  }
  return absl::OkStatus();
}

bool GridConnected(const OccupancyGrid& g, const Vec2& a, const Vec2& b) {
  if (!GridPointFree(g, a) || !GridPointFree(g, b)) return false;
  // The free cells whose closure holds p.
  auto cells_of = [&](const Vec2& p) {
    int i, j;
    bool on_x, on_y;
    Locate(
        p.x(), g.origin.x(), g.resolution, [&](int k) { return LineX(g, k); }, &i, &on_x);
    Locate(
        p.y(), g.origin.y(), g.resolution, [&](int k) { return LineY(g, k); }, &j, &on_y);
    std::vector<std::pair<int, int>> out;
    for (int ci : on_x ? std::vector<int>{i - 1, i} : std::vector<int>{i}) {
      for (int cj : on_y ? std::vector<int>{j - 1, j} : std::vector<int>{j}) {
        if (!g.Blocked(ci, cj)) out.emplace_back(ci, cj);
      }
    }
    return out;
  };
  std::vector<uint8_t> seen(static_cast<size_t>(g.width) * g.height, 0);
  std::deque<std::pair<int, int>> queue;
  for (const auto& c : cells_of(a)) {
    seen[static_cast<size_t>(c.second) * g.width + c.first] = 1;
    queue.push_back(c);
  }
  while (!queue.empty()) {
    const auto [i, j] = queue.front();
    queue.pop_front();
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int ni = i + di[k], nj = j + dj[k];
      if (g.Blocked(ni, nj)) continue;
      uint8_t& s = seen[static_cast<size_t>(nj) * g.width + ni];
      if (s) continue;
      s = 1;
      queue.emplace_back(ni, nj);
    }
  }
  for (const auto& c : cells_of(b)) {
    if (seen[static_cast<size_t>(c.second) * g.width + c.first]) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------
// Generators.

RectWorld RandomRectWorld(uint64_t seed, const RandomRectOptions& o) {
  std::mt19937_64 rng(seed);
  auto uni = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto chance = [&](double p) { return uni(0, 1) < p; };
  auto snap = [&](double v) { return o.lattice > 0 ? std::round(v / o.lattice) * o.lattice : v; };
  RectWorld w;
  w.name = absl::StrCat("random-rect-", seed);
  w.width = std::max(snap(uni(o.min_size, o.max_size)), o.lattice > 0 ? 2 * o.lattice : 1.0);
  w.height = std::max(snap(uni(o.min_size, o.max_size)), o.lattice > 0 ? 2 * o.lattice : 1.0);
  const int n = std::uniform_int_distribution<int>(o.min_obstacles, o.max_obstacles)(rng);
  const bool may_leave = chance(0.2);  // Some worlds have boxes crossing the border.
  for (int k = 0; k < n; ++k) {
    const double bw = uni(o.min_box, o.max_box), bh = uni(o.min_box, o.max_box);
    double x0 = uni(-0.1 * w.width, w.width), y0 = uni(-0.1 * w.height, w.height);
    double x1 = x0 + bw, y1 = y0 + bh;
    if (chance(o.border_probability)) x0 = 0;
    if (chance(o.border_probability)) y0 = 0;
    if (chance(o.border_probability)) x1 = w.width;
    if (chance(o.border_probability)) y1 = w.height;
    Box b{Vec2(snap(x0), snap(y0)), Vec2(snap(x1), snap(y1))};
    if (!may_leave) {
      b.min = b.min.cwiseMax(Vec2(0, 0));
      b.max = b.max.cwiseMin(Vec2(w.width, w.height));
    }
    if (b.min.x() > b.max.x() || b.min.y() > b.max.y()) continue;
    // Walls drawn from pieces: the box split into 2 to 4 touching parts
    // along one axis (at lattice points, so the parts share their edges).
    if (chance(o.split_probability) && b.Width() > 0 && b.Height() > 0) {
      const int axis = chance(0.5) ? 0 : 1;
      const int parts = std::uniform_int_distribution<int>(2, 4)(rng);
      std::vector<double> cuts{b.min[axis], b.max[axis]};
      for (int c = 1; c < parts; ++c) {
        const double v = snap(uni(b.min[axis], b.max[axis]));
        if (v > b.min[axis] && v < b.max[axis]) cuts.push_back(v);
      }
      std::sort(cuts.begin(), cuts.end());
      cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
      for (size_t c = 0; c + 1 < cuts.size(); ++c) {
        Box piece = b;
        piece.min[axis] = cuts[c];
        piece.max[axis] = cuts[c + 1];
        w.obstacles.push_back(piece);
      }
    } else {
      w.obstacles.push_back(b);
    }
    // A box touching this one only at a corner (a pinch between them).
    if (chance(o.corner_contact_probability) && b.Width() > 0 && b.Height() > 0) {
      const double cw =
          std::max(snap(uni(o.min_box, o.max_box) / 2), o.lattice > 0 ? o.lattice : 1.0);
      const double ch =
          std::max(snap(uni(o.min_box, o.max_box) / 2), o.lattice > 0 ? o.lattice : 1.0);
      const bool right = chance(0.5), up = chance(0.5);
      const Vec2 c(right ? b.max.x() : b.min.x(), up ? b.max.y() : b.min.y());
      const Vec2 far = c + Vec2(right ? cw : -cw, up ? ch : -ch);
      w.obstacles.push_back(Box{c.cwiseMin(far), c.cwiseMax(far)});
    }
  }
  return w;
}

OccupancyGrid RandomGrid(uint64_t seed, const RandomGridOptions& o) {
  std::mt19937_64 rng(seed);
  auto uni_int = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  OccupancyGrid g;
  g.name = absl::StrCat("random-grid-", seed);
  g.width = uni_int(o.min_size, o.max_size);
  g.height = uni_int(o.min_size, o.max_size);
  g.resolution = o.resolution;
  g.origin = o.origin;
  g.blocked.assign(static_cast<size_t>(g.width) * g.height, 0);
  const double density = std::uniform_real_distribution<double>(o.min_density, o.max_density)(rng);
  for (auto& c : g.blocked) c = std::uniform_real_distribution<double>(0, 1)(rng) < density;
  const int blobs = uni_int(0, o.max_blobs);
  for (int k = 0; k < blobs; ++k) {
    const int w = uni_int(1, std::max(1, g.width / 2)), h = uni_int(1, std::max(1, g.height / 2));
    const int x = uni_int(0, g.width - 1), y = uni_int(0, g.height - 1);
    for (int j = y; j < std::min(g.height, y + h); ++j)
      for (int i = x; i < std::min(g.width, x + w); ++i) g.blocked[j * g.width + i] = 1;
  }
  return g;
}

std::optional<Vec2> RandomFreePoint(const Map& map, std::mt19937_64& rng) {
  auto uni = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const auto* w = std::get_if<RectWorld>(&map);
  const auto* g = std::get_if<OccupancyGrid>(&map);
  const Lattice lattice = MakeLattice(map);
  for (int attempt = 0; attempt < 4000; ++attempt) {
    Vec2 p;
    if (w != nullptr) {
      const int kind = w->obstacles.empty() ? pick(2) : pick(5);
      switch (kind) {
        case 0:
          p = Vec2(uni(0, w->width), uni(0, w->height));
          break;
        case 1:
          p = Vec2(std::round(uni(0, w->width)), std::round(uni(0, w->height)));
          break;
        case 2: {
          const Box& b = w->obstacles[pick(static_cast<int>(w->obstacles.size()))];
          p = Vec2(pick(2) ? b.min.x() : b.max.x(), pick(2) ? b.min.y() : b.max.y());
          break;
        }
        case 3: {
          const Box& b = w->obstacles[pick(static_cast<int>(w->obstacles.size()))];
          if (pick(2)) {
            p = Vec2(pick(2) ? b.min.x() : b.max.x(), uni(b.min.y(), b.max.y()));
          } else {
            p = Vec2(uni(b.min.x(), b.max.x()), pick(2) ? b.min.y() : b.max.y());
          }
          break;
        }
        default:
          p = pick(2) ? Vec2(pick(2) ? 0.0 : w->width, uni(0, w->height))
                      : Vec2(uni(0, w->width), pick(2) ? 0.0 : w->height);
          break;
      }
    } else {
      auto vx = [&](double cells) { return g->origin.x() + cells * g->resolution; };
      auto vy = [&](double cells) { return g->origin.y() + cells * g->resolution; };
      const int ci = pick(g->width), cj = pick(g->height);
      switch (pick(5)) {
        case 0:
          p = Vec2(vx(uni(0, g->width)), vy(uni(0, g->height)));
          break;
        case 1:
          p = g->CellCenter(ci, cj);
          break;
        case 2:
          p = Vec2(vx(pick(g->width + 1)), vy(pick(g->height + 1)));
          break;
        case 3:
          p = pick(2) ? Vec2(vx(pick(g->width + 1)), vy(uni(0, g->height)))
                      : Vec2(vx(uni(0, g->width)), vy(pick(g->height + 1)));
          break;
        default:
          p = pick(2) ? Vec2(vx(pick(2) ? 0 : g->width), vy(uni(0, g->height)))
                      : Vec2(vx(uni(0, g->width)), vy(pick(2) ? 0 : g->height));
          break;
      }
    }
    if (LatticePointFree(lattice, p)) return p;
  }
  return std::nullopt;
}

BruteShortestPaths::BruteShortestPaths(const Map& map) : map_(map) {
  if (const auto* w = std::get_if<RectWorld>(&map)) {
    for (const Box& b : w->obstacles) {
      for (const Vec2& c : {b.min, Vec2(b.max.x(), b.min.y()), b.max, Vec2(b.min.x(), b.max.y())})
        Add(c);
    }
  } else {
    const auto& g = std::get<OccupancyGrid>(map);
    for (int j = 0; j <= g.height; ++j)
      for (int i = 0; i <= g.width; ++i) {
        if (g.Blocked(i - 1, j - 1) || g.Blocked(i, j - 1) || g.Blocked(i - 1, j) ||
            g.Blocked(i, j)) {
          Add(g.origin + Vec2(i * g.resolution, j * g.resolution));
        }
      }
  }
  const size_t n = pts_.size();
  vis_.assign(n * n, 0);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b)
      vis_[a * n + b] = vis_[b * n + a] = BruteSegmentFree(map_, pts_[a], pts_[b]);
}

double BruteShortestPaths::Length(const Vec2& s, const Vec2& t) const {
  if (!BrutePointFree(map_, s) || !BrutePointFree(map_, t)) return -1;
  if (BruteSegmentFree(map_, s, t)) return (t - s).norm();
  const size_t n = pts_.size();
  std::vector<double> dist(n, INFINITY);
  std::vector<char> done(n, 0);
  for (size_t k = 0; k < n; ++k)
    if (BruteSegmentFree(map_, s, pts_[k])) dist[k] = (pts_[k] - s).norm();
  double best = INFINITY;
  for (size_t it = 0; it < n; ++it) {
    size_t v = n;
    for (size_t k = 0; k < n; ++k)
      if (!done[k] && dist[k] < INFINITY && (v == n || dist[k] < dist[v])) v = k;
    if (v == n) break;
    done[v] = 1;
    if (BruteSegmentFree(map_, pts_[v], t)) best = std::min(best, dist[v] + (t - pts_[v]).norm());
    for (size_t w = 0; w < n; ++w)
      if (vis_[v * n + w]) dist[w] = std::min(dist[w], dist[v] + (pts_[w] - pts_[v]).norm());
  }
  return best < INFINITY ? best : -1;
}

void BruteShortestPaths::Add(const Vec2& p) {
  if (!BrutePointFree(map_, p)) return;
  if (std::find(pts_.begin(), pts_.end(), p) == pts_.end()) pts_.push_back(p);
}

}  // namespace dpnav::testing
