#include "tests/testing/fleet_checker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "absl/strings/str_cat.h"
#include "tests/testing/brute_force.h"

namespace dpnav::testing {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-9;

// A piece of a robot's motion: at time t0 at `from`, moving with velocity
// `vel` until t1 (kInf for the stay at the goal).
struct Piece {
  double t0, t1;
  Vec2 from, vel;
};

std::vector<Piece> Pieces(const TimedPath& path) {
  std::vector<Piece> out;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const double dt = path[k + 1].t - path[k].t;
    if (dt <= 0) continue;  // An instant: its point is also the next piece's start.
    out.push_back({path[k].t, path[k + 1].t, path[k].p, (path[k + 1].p - path[k].p) / dt});
  }
  out.push_back({path.back().t, kInf, path.back().p, Vec2(0, 0)});
  return out;
}

}  // namespace

double LeastDistanceOfLinearMotions(const Vec2& a, const Vec2& u, const Vec2& b, const Vec2& w,
                                    double dt) {
  // |(a - b) + (u - w) s|^2 is a parabola in s; its least value on [0, dt]
  // is at the vertex when that lies inside, else at an end.
  const double dx = a.x() - b.x(), dy = a.y() - b.y();
  const double ex = u.x() - w.x(), ey = u.y() - w.y();
  const double quad = ex * ex + ey * ey;
  auto at = [&](double s) { return std::hypot(dx + ex * s, dy + ey * s); };
  double best = std::min(at(0), std::isfinite(dt) ? at(dt) : kInf);
  if (quad > 0) {
    const double vertex = -(dx * ex + dy * ey) / quad;
    if (vertex > 0 && vertex < dt) best = std::min(best, at(vertex));
  }
  return best;
}

absl::Status CheckFleet(const Map& map, const std::vector<CheckedRobot>& robots,
                        const std::vector<TimedPath>& paths) {
  if (robots.size() != paths.size()) {
    return absl::FailedPreconditionError("one timed path per robot expected");
  }
  std::map<double, Map> grown;
  for (size_t i = 0; i < robots.size(); ++i) {
    const CheckedRobot& r = robots[i];
    const TimedPath& p = paths[i];
    const std::string who = absl::StrCat("robot ", i, ": ");
    if (p.empty()) return absl::FailedPreconditionError(who + "empty path");
    if ((p.front().p - r.start).norm() > kTol || p.front().t != 0) {
      return absl::FailedPreconditionError(who + "does not start at its start at t = 0");
    }
    if ((p.back().p - r.goal).norm() > kTol) {
      return absl::FailedPreconditionError(who + "does not end at its goal");
    }
    Polyline line;
    for (size_t k = 0; k < p.size(); ++k) {
      if (!std::isfinite(p[k].t) || !IsFinite(p[k].p)) {
        return absl::FailedPreconditionError(who + "a point is not finite");
      }
      if (k > 0) {
        const double dt = p[k].t - p[k - 1].t;
        const double d = (p[k].p - p[k - 1].p).norm();
        if (dt < 0)
          return absl::FailedPreconditionError(absl::StrCat(who, "time goes back at ", k));
        if (d > r.speed * dt * (1 + kTol) + kTol) {
          return absl::FailedPreconditionError(absl::StrCat(who, "faster than its speed at ", k));
        }
      }
      if (line.empty() || line.back() != p[k].p) line.push_back(p[k].p);
    }
    auto it = grown.find(r.radius);
    if (it == grown.end()) {
      auto inflated = InflateMap(map, r.radius);
      if (!inflated.ok()) return inflated.status();
      it = grown.emplace(r.radius, *std::move(inflated)).first;
    }
    if (absl::Status st = IsValidPath(it->second, line); !st.ok()) {
      return absl::FailedPreconditionError(who + std::string(st.message()));
    }
  }
  std::vector<std::vector<Piece>> pieces;
  for (const TimedPath& p : paths) pieces.push_back(Pieces(p));
  for (size_t i = 0; i < robots.size(); ++i) {
    for (size_t j = i + 1; j < robots.size(); ++j) {
      const double need = robots[i].radius + robots[j].radius - kTol;
      // Both piece lists are in time order: walk them together.
      size_t a = 0, b = 0;
      while (a < pieces[i].size() && b < pieces[j].size()) {
        const Piece& pa = pieces[i][a];
        const Piece& pb = pieces[j][b];
        const double lo = std::max(pa.t0, pb.t0), hi = std::min(pa.t1, pb.t1);
        if (lo <= hi) {
          const Vec2 xa = pa.from + pa.vel * (lo - pa.t0);
          const Vec2 xb = pb.from + pb.vel * (lo - pb.t0);
          const double d = LeastDistanceOfLinearMotions(xa, pa.vel, xb, pb.vel, hi - lo);
          if (d < need) {
            return absl::FailedPreconditionError(absl::StrCat(
                "robots ", i, " and ", j, " come ", d, " apart (need ",
                robots[i].radius + robots[j].radius, ") between t = ", lo, " and ", hi));
          }
        }
        if (pa.t1 < pb.t1) {
          ++a;
        } else {
          ++b;
        }
      }
    }
  }
  return absl::OkStatus();
}

}  // namespace dpnav::testing
