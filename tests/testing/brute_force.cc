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
// Rectangle worlds.

bool RectPointFree(const RectWorld& w, const Vec2& p) {
  if (!(p.x() >= 0 && p.x() <= w.width && p.y() >= 0 && p.y() <= w.height)) return false;
  for (const Box& b : w.obstacles) {
    if (b.min.x() < p.x() && p.x() < b.max.x() && b.min.y() < p.y() && p.y() < b.max.y()) {
      return false;
    }
  }
  return true;
}

bool RectSegmentFree(const RectWorld& w, const Vec2& a, const Vec2& b) {
  if (!RectPointFree(w, a) || !RectPointFree(w, b)) return false;
  for (const Box& o : w.obstacles) {
    if (!(o.max.x() > o.min.x() && o.max.y() > o.min.y())) continue;  // No interior.
    if (SegmentMeetsOpenBox(a, b, o.min, o.max)) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------
// Grids. Lattice line k lies at origin + k * resolution (as OccupancyGrid::CellBox).

double LineX(const OccupancyGrid& g, int k) { return g.origin.x() + k * g.resolution; }
double LineY(const OccupancyGrid& g, int k) { return g.origin.y() + k * g.resolution; }
Vec2 Vertex(const OccupancyGrid& g, int i, int j) {
  return g.origin + Vec2(i * g.resolution, j * g.resolution);
}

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

bool VertexFreeAt(const OccupancyGrid& g, int i, int j) {
  const bool sw = g.Blocked(i - 1, j - 1), se = g.Blocked(i, j - 1);
  const bool nw = g.Blocked(i - 1, j), ne = g.Blocked(i, j);
  if (sw && se && nw && ne) return false;
  if (sw && ne && !se && !nw) return false;
  if (se && nw && !sw && !ne) return false;
  return true;
}

bool GridPointFree(const OccupancyGrid& g, const Vec2& p) {
  if (!(p.x() >= LineX(g, 0) && p.x() <= LineX(g, g.width) && p.y() >= LineY(g, 0) &&
        p.y() <= LineY(g, g.height))) {
    return false;
  }
  int i, j;
  bool on_x, on_y;
  Locate(
      p.x(), g.origin.x(), g.resolution, [&](int k) { return LineX(g, k); }, &i, &on_x);
  Locate(
      p.y(), g.origin.y(), g.resolution, [&](int k) { return LineY(g, k); }, &j, &on_y);
  if (on_x && on_y) return VertexFreeAt(g, i, j);
  if (on_x) return !(g.Blocked(i - 1, j) && g.Blocked(i, j));
  if (on_y) return !(g.Blocked(i, j - 1) && g.Blocked(i, j));
  return !g.Blocked(i, j);
}

bool GridSegmentFree(const OccupancyGrid& g, const Vec2& a, const Vec2& b) {
  if (!GridPointFree(g, a) || !GridPointFree(g, b)) return false;
  if (a == b) return true;
  const double res = g.resolution;
  auto idx = [&](double v, double o) { return static_cast<int>(std::floor((v - o) / res)); };
  const int i0 = std::max(-1, idx(std::min(a.x(), b.x()), g.origin.x()) - 2);
  const int i1 = std::min(g.width, idx(std::max(a.x(), b.x()), g.origin.x()) + 2);
  const int j0 = std::max(-1, idx(std::min(a.y(), b.y()), g.origin.y()) - 2);
  const int j1 = std::min(g.height, idx(std::max(a.y(), b.y()), g.origin.y()) + 2);
  // A cheap, generous filter: only features within 1.5 cells of the line
  // can meet the segment (the exact tests decide).
  const Vec2 d = b - a;
  const double len = d.norm();
  auto near = [&](const Vec2& c) {
    return std::abs(d.x() * (c.y() - a.y()) - d.y() * (c.x() - a.x())) <= 1.5 * res * len;
  };
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const Vec2 v = Vertex(g, i, j);
      // Cell (i, j).
      if (g.Blocked(i, j)) {
        const Vec2 hi = Vertex(g, i + 1, j + 1);
        if (near(0.5 * (v + hi)) && SegmentMeetsOpenBox(a, b, v, hi)) return false;
      }
      if (i < 0 || j < 0 || i > g.width || j > g.height || !near(v)) continue;
      // Vertex (i, j).
      if (!VertexFreeAt(g, i, j) && OnSegment(a, b, v)) return false;
      // The edge up from the vertex, between cells (i - 1, j) and (i, j).
      if (j < g.height && g.Blocked(i - 1, j) && g.Blocked(i, j) &&
          MeetsOpenEdge(a, b, v, Vertex(g, i, j + 1))) {
        return false;
      }
      // The edge right of the vertex, between cells (i, j - 1) and (i, j).
      if (i < g.width && g.Blocked(i, j - 1) && g.Blocked(i, j) &&
          MeetsOpenEdge(a, b, v, Vertex(g, i + 1, j))) {
        return false;
      }
    }
  }
  return true;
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

bool BrutePointFree(const Map& map, const Vec2& p) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
  if (const auto* w = std::get_if<RectWorld>(&map)) return RectPointFree(*w, p);
  return GridPointFree(std::get<OccupancyGrid>(map), p);
}

bool BruteSegmentFree(const Map& map, const Vec2& a, const Vec2& b) {
  if (!BrutePointFree(map, a) || !BrutePointFree(map, b)) return false;
  if (const auto* w = std::get_if<RectWorld>(&map)) return RectSegmentFree(*w, a, b);
  return GridSegmentFree(std::get<OccupancyGrid>(map), a, b);
}

absl::Status IsValidPath(const Map& map, const Polyline& path) {
  if (path.empty()) return absl::FailedPreconditionError("empty path");
  for (size_t k = 0; k < path.size(); ++k) {
    if (!BrutePointFree(map, path[k])) {
      return absl::FailedPreconditionError(
          absl::StrCat("point ", k, " ", Pt(path[k]), " is not free"));
    }
  }
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    if (!BruteSegmentFree(map, path[k], path[k + 1])) {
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
    w.obstacles.push_back(b);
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
    if (BrutePointFree(map, p)) return p;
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
