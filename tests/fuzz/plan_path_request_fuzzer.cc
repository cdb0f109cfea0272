// Fuzz target: arbitrary bytes as a serialized dpnav.v1.PlanPathRequest, run
// through the code the PlanPath handler runs, minus the network: the
// reactor's CheckPlanPath, the worker's MapRegistry::Acquire (a robot radius
// in the request prepares and caches that variant, as in the server), and
// PlanPathOnMap (DP options against the map, Plan(), the response).
//
// Two small maps are registered once (a 16 x 16 grid and a 10 x 10 rectangle
// world on a 40 x 40 raster). Map ids are content hashes the fuzzer cannot
// guess, so a request that passes validation is sent to one of them (by the
// parity of its id's last character); CheckMapId still sees the fuzzed id.
//
// Invariants: the status is one the service documents; an OK response with
// OUTCOME_OK has a path from the start to goal_used that is free on the
// prepared map.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/planning/prepared_map.h"
#include "core/planning/stop_condition.h"
#include "dpnav/v1/dpnav.pb.h"
#include "google/protobuf/stubs/logging.h"
#include "server/map_codec.h"
#include "server/map_registry.h"
#include "server/planner_service.h"
#include "server/request_validation.h"
#include "server/status_mapping.h"
#include "spdlog/spdlog.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

using dpnav::server::MapRegistry;

struct World {
  std::unique_ptr<MapRegistry> registry;
  std::string ids[2];
};

std::string RegisterOrDie(MapRegistry* registry, const dpnav::v1::Map& map,
                          const dpnav::v1::PrepareOptions& options) {
  auto canonical = dpnav::server::DecodeRegistration(map, options, dpnav::server::MapLimits{});
  FUZZ_CHECK(canonical.ok());
  auto registered = registry->Register(*canonical);
  FUZZ_CHECK(registered.ok());
  return registered->summary.id;
}

World* MakeWorld() {
  spdlog::set_level(spdlog::level::off);
  // Protobuf logs every string field with invalid UTF-8 it refuses to parse.
  google::protobuf::SetLogHandler(nullptr);
  auto* w = new World;
  MapRegistry::Options options;
  options.cache_bytes = size_t{16} << 20;  // Evicts radius variants; memory stays bounded.
  w->registry = std::make_unique<MapRegistry>(options);

  // A 16 x 16 grid: a wall at i = 8 with a gap at j = 11..12, a block, a pinch.
  dpnav::v1::Map grid;
  grid.set_name("fuzz_grid");
  auto* g = grid.mutable_grid();
  g->set_width(16);
  g->set_height(16);
  g->set_resolution(0.5);
  g->mutable_origin()->set_x(-2);
  g->mutable_origin()->set_y(1);
  std::string cells(16 * 16, '\0');
  for (int j = 0; j < 16; ++j) {
    if (j != 11 && j != 12) cells[j * 16 + 8] = 1;
  }
  for (int j = 2; j < 5; ++j) {
    for (int i = 2; i < 5; ++i) cells[j * 16 + i] = 1;
  }
  cells[14 * 16 + 3] = 1;
  cells[15 * 16 + 4] = 1;
  g->set_cells(cells);
  dpnav::v1::PrepareOptions grid_options;
  w->ids[0] = RegisterOrDie(w->registry.get(), grid, grid_options);

  // A 10 x 10 rectangle world with three obstacles, one touching the border.
  dpnav::v1::Map rect;
  rect.set_name("fuzz_rect");
  auto* r = rect.mutable_rect_world();
  r->set_width(10);
  r->set_height(10);
  const double boxes[3][4] = {{2, 2, 4, 8}, {5, 0, 6, 6}, {7, 7, 9.5, 8}};
  for (const auto& b : boxes) {
    auto* o = r->add_obstacles();
    o->set_min_x(b[0]);
    o->set_min_y(b[1]);
    o->set_max_x(b[2]);
    o->set_max_y(b[3]);
  }
  dpnav::v1::PrepareOptions rect_options;
  rect_options.set_raster_resolution(0.25);
  w->ids[1] = RegisterOrDie(w->registry.get(), rect, rect_options);
  return w;
}

bool Documented(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
    case grpc::StatusCode::CANCELLED:
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::FAILED_PRECONDITION:
      return true;
    default:
      return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static World* const world = MakeWorld();
  dpnav::v1::PlanPathRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;

  // The reactor's checks.
  const absl::Status valid = dpnav::server::CheckPlanPath(request);
  if (!valid.ok()) {
    FUZZ_CHECK(valid.code() == absl::StatusCode::kInvalidArgument ||
               valid.code() == absl::StatusCode::kResourceExhausted);
    FUZZ_CHECK(!valid.message().empty());
    return 0;
  }
  const std::string& id = request.map_id();
  request.set_map_id(world->ids[static_cast<unsigned char>(id.back()) & 1]);

  // The worker's part, under a deadline as a client would set.
  const dpnav::StopCondition stop(absl::Now() + absl::Seconds(5), {});
  auto prepared = world->registry->Acquire(request.map_id(),
                                           dpnav::server::RobotRadiusOf(request.options()), stop);
  if (!prepared.ok()) {
    FUZZ_CHECK(Documented(dpnav::server::ToGrpcStatus(prepared.status()).error_code()));
    return 0;
  }
  dpnav::v1::PlanPathResponse response;
  const grpc::Status s =
      dpnav::server::PlanPathOnMap(**prepared, request, stop, 0, nullptr, &response);
  FUZZ_CHECK(Documented(s.error_code()));
  if (std::getenv("DPNAV_FUZZ_VERBOSE") != nullptr) {  // For checking what the seeds reach.
    std::fprintf(stderr, "status %d outcome %d path %d: %s\n", static_cast<int>(s.error_code()),
                 static_cast<int>(response.outcome()), response.path_size(),
                 s.error_message().c_str());
  }
  if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    std::fprintf(stderr, "slow: a plan on a 16 x 16 map ran into a 5 s deadline\n");
  }
  if (!s.ok()) {
    FUZZ_CHECK(!s.error_message().empty());
    return 0;
  }
  if (response.outcome() == dpnav::v1::OUTCOME_OK) {
    FUZZ_CHECK(response.path_size() >= 1);
    dpnav::Polyline path;
    for (const auto& p : response.path()) {
      FUZZ_CHECK(std::isfinite(p.x()) && std::isfinite(p.y()));
      path.emplace_back(p.x(), p.y());
    }
    FUZZ_CHECK(path.front().x() == request.start().x() && path.front().y() == request.start().y());
    FUZZ_CHECK(path.back().x() == response.goal_used().x() &&
               path.back().y() == response.goal_used().y());
    FUZZ_CHECK((*prepared)->checker().PathFree(path));
    FUZZ_CHECK(std::isfinite(response.length()) && response.length() >= 0);
  }
  return 0;
}
