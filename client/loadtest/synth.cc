// Random free start/goal pairs on a map, as a replay file's records.
#include "client/loadtest/synth.h"

#include <cmath>
#include <random>

#include "absl/strings/str_cat.h"
#include "core/io/map_io.h"
#include "core/planning/collision.h"
#include "core/planning/map.h"
#include "dpnav/client.h"

namespace dpnav::loadtest {
namespace {

constexpr int64_t kMaxSynthRequests = int64_t{10} << 20;
constexpr int kMaxDrawsPerPoint = 100000;

}  // namespace

absl::StatusOr<std::vector<v1::RecordedRequest>> Synthesize(const SynthOptions& options) {
  if (options.requests < 1 || options.requests > kMaxSynthRequests) {
    return absl::InvalidArgumentError(
        absl::StrCat("--requests must be in [1, ", kMaxSynthRequests, "]"));
  }
  if (!(options.rate > 0) || !std::isfinite(options.rate)) {
    return absl::InvalidArgumentError("--rate must be a positive number");
  }
  if (!(options.robot_radius >= 0) || !std::isfinite(options.robot_radius)) {
    return absl::InvalidArgumentError("--robot-radius must be >= 0");
  }
  v1::Planner planner = v1::PLANNER_UNSPECIFIED;
  if (!options.planner.empty()) {
    auto p = PlannerFromName(options.planner);
    if (!p.ok()) return p.status();
    planner = *p;
  }
  // The map as the server will see it (for sampling) and as it is sent.
  // (An absolute or escaping YAML image path is refused, as RegisterMapFile does.)
  auto map = ReadMapFile(options.map_path, MapReadOptions());
  if (!map.ok()) return map.status();
  if (options.robot_radius > 0) {
    auto grown = InflateMap(*map, options.robot_radius);
    if (!grown.ok()) return grown.status();
    map = *std::move(grown);
  }
  auto encoded = ReadEncodedMapFile(options.map_path);
  if (!encoded.ok()) return encoded.status();

  std::vector<v1::RecordedRequest> records;
  records.reserve(static_cast<size_t>(options.requests) + 1);
  v1::RecordedRequest& header = records.emplace_back();
  *header.mutable_register_map()->mutable_map() = *std::move(encoded);
  header.mutable_register_map()->mutable_options()->set_robot_radius(options.robot_radius);

  const auto checker = MakeCollisionChecker(*map);
  const Box bounds = MapBounds(*map);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> ux(bounds.min.x(), bounds.max.x());
  std::uniform_real_distribution<double> uy(bounds.min.y(), bounds.max.y());
  std::exponential_distribution<double> gap(options.rate);
  auto draw = [&]() -> absl::StatusOr<Vec2> {
    for (int k = 0; k < kMaxDrawsPerPoint; ++k) {
      Vec2 p(ux(rng), uy(rng));
      if (checker->PointFree(p)) return p;
    }
    return absl::FailedPreconditionError(
        absl::StrCat("found no free point in ", kMaxDrawsPerPoint, " draws on ", options.map_path));
  };

  // Arrivals start at 1 s after the epoch: deterministic, and never 0.
  double t_ns = 1e9;
  for (int64_t i = 0; i < options.requests; ++i) {
    auto start = draw();
    if (!start.ok()) return start.status();
    auto goal = draw();
    if (!goal.ok()) return goal.status();
    v1::RecordedRequest& record = records.emplace_back();
    record.set_arrival_unix_nanos(static_cast<int64_t>(t_ns));
    v1::PlanPathRequest* req = record.mutable_plan_path();
    req->mutable_start()->set_x(start->x());
    req->mutable_start()->set_y(start->y());
    req->mutable_goal()->set_x(goal->x());
    req->mutable_goal()->set_y(goal->y());
    if (planner != v1::PLANNER_UNSPECIFIED) req->mutable_options()->set_planner(planner);
    t_ns += options.poisson ? gap(rng) * 1e9 : 1e9 / options.rate;
  }
  return records;
}

}  // namespace dpnav::loadtest
