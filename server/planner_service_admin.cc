// PlannerService's map administration (RegisterMap, GetMap, ListMaps,
// DeleteMap) and live maps (UpdateMap, WatchMap): every call runs on the admin
// pool, so a preparation never holds a planning worker.
#include <string>
#include <utility>

#include "server/map_updates.h"
#include "server/map_watch.h"
#include "server/planner_call.h"
#include "server/planner_service.h"
#include "server/request_validation.h"
#include "server/reservations.h"
#include "server/status_mapping.h"
#include "server/untrusted_text.h"
#include "spdlog/spdlog.h"

namespace dpnav::server {

// ----------------------------------------------------------- administration

grpc::ServerUnaryReactor* PlannerService::RegisterMap(grpc::CallbackServerContext* ctx,
                                                      const v1::RegisterMapRequest* request,
                                                      v1::RegisterMapResponse* response) {
  auto* call = new Call(this, "RegisterMap", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/true);
  if (s.ok() && request->map().kind_case() == v1::Map::KIND_NOT_SET) {
    s = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                     "map: no map given (set one of rect_world, grid or encoded)");
  }
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.admin_pool, call,
          [this, call, request, response] { RunRegisterMap(call, request, response); });
  return call;
}

void PlannerService::RunRegisterMap(Call* call, const v1::RegisterMapRequest* request,
                                    v1::RegisterMapResponse* response) {
  auto decoded = DecodeRegistration(request->map(), request->options(), deps_.limits.map);
  if (!decoded.ok()) {
    spdlog::info("RegisterMap refused: {}", EscapeUntrusted(decoded.status().ToString()));
    return call->Reply(ToGrpcStatus(decoded.status()));
  }
  auto registered = deps_.registry->Register(*decoded);
  if (!registered.ok()) {
    spdlog::warn("RegisterMap {} failed: {}", decoded->id,
                 EscapeUntrusted(registered.status().ToString()));
    return call->Reply(ToGrpcStatus(registered.status()));
  }
  const MapSummary& m = registered->summary;
  spdlog::info(
      "map {} '{}' {}: {} {:.6g}x{:.6g} radius {:.6g}, raster {}x{}, skeleton {} vertices {} "
      "arcs, prepared in {:.1f} ms, {} bytes",
      m.id, EscapeUntrusted(m.name),
      registered->already_registered ? "already registered" : "registered", m.kind,
      m.bounds.Width(), m.bounds.Height(), m.options.robot_radius, m.stats.raster_width,
      m.stats.raster_height, m.stats.skeleton_vertices, m.stats.skeleton_arcs, m.stats.prepare_ms,
      m.stats.bytes_held);
  response->set_map_id(m.id);
  response->set_already_registered(registered->already_registered);
  ToProtoInfo(m, response->mutable_info());
  call->Reply(grpc::Status::OK);
}

grpc::ServerUnaryReactor* PlannerService::GetMap(grpc::CallbackServerContext* ctx,
                                                 const v1::GetMapRequest* request,
                                                 v1::GetMapResponse* response) {
  auto* call = new Call(this, "GetMap", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/false);
  if (s.ok()) s = ToGrpcStatus(CheckMapId(request->map_id()));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.admin_pool, call, [this, call, request, response] {
    auto summary = deps_.registry->Get(request->map_id());
    if (!summary.ok()) return call->Reply(ToGrpcStatus(summary.status()));
    ToProtoInfo(*summary, response->mutable_info());
    call->Reply(grpc::Status::OK);
  });
  return call;
}

grpc::ServerUnaryReactor* PlannerService::ListMaps(grpc::CallbackServerContext* ctx,
                                                   const v1::ListMapsRequest* /*request*/,
                                                   v1::ListMapsResponse* response) {
  auto* call = new Call(this, "ListMaps", ctx);
  if (grpc::Status s = Admit(*ctx, /*mutating=*/false); !s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.admin_pool, call, [this, call, response] {
    for (const MapSummary& m : deps_.registry->List()) ToProtoInfo(m, response->add_maps());
    call->Reply(grpc::Status::OK);
  });
  return call;
}

grpc::ServerUnaryReactor* PlannerService::DeleteMap(grpc::CallbackServerContext* ctx,
                                                    const v1::DeleteMapRequest* request,
                                                    v1::DeleteMapResponse* /*response*/) {
  auto* call = new Call(this, "DeleteMap", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/true);
  if (s.ok()) s = ToGrpcStatus(CheckMapId(request->map_id()));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.admin_pool, call, [this, call, request] {
    absl::Status deleted = deps_.registry->Delete(request->map_id());
    if (deleted.ok()) spdlog::info("map {} deleted", request->map_id());
    call->Reply(ToGrpcStatus(deleted));
  });
  return call;
}

// ------------------------------------------------------------- live maps

grpc::ServerUnaryReactor* PlannerService::UpdateMap(grpc::CallbackServerContext* ctx,
                                                    const v1::UpdateMapRequest* request,
                                                    v1::UpdateMapResponse* response) {
  auto* call = new Call(this, "UpdateMap", ctx);
  grpc::Status s = Admit(*ctx, /*mutating=*/true);
  if (s.ok()) s = ToGrpcStatus(CheckUpdateMap(*request));
  if (!s.ok()) {
    call->Reply(s);
    return call;
  }
  Enqueue(deps_.admin_pool, call, [this, call, request, response] {
    auto updated =
        deps_.registry->Update(request->map_id(), EditFromProto(*request), TtlFromProto(*request));
    if (!updated.ok()) return call->Reply(ToGrpcStatus(updated.status()));
    const MapSummary& m = updated->summary;
    if (updated->already_registered) {
      spdlog::info("update of {} gives map {}, already registered", request->map_id(), m.id);
    } else {
      spdlog::info("map {} version {} of {}: prepared in {:.1f} ms", m.id, m.version.number,
                   m.version.parent_id, m.stats.prepare_ms);
    }
    response->set_map_id(m.id);
    response->set_already_registered(updated->already_registered);
    ToProtoInfo(m, response->mutable_info());
    // The reservations the new version breaks (server/reservations.h).
    auto broken =
        BrokenReservations(*reservations_, *deps_.registry, request->map_id(), m.id, call->Stop());
    if (!broken.ok()) return call->Reply(ToGrpcStatus(broken.status()));
    for (std::string& id : *broken) response->add_broken_reservations(std::move(id));
    call->Reply(grpc::Status::OK);
  });
  return call;
}

grpc::ServerWriteReactor<v1::WatchMapEvent>* PlannerService::WatchMap(
    grpc::CallbackServerContext* ctx, const v1::WatchMapRequest* request) {
  grpc::Status s = Admit(*ctx, /*mutating=*/false);
  if (s.ok()) s = ToGrpcStatus(CheckMapId(request->map_id()));
  if (s.ok() && deps_.watch == nullptr) {
    s = grpc::Status(grpc::StatusCode::UNIMPLEMENTED, "this server does not watch maps");
  }
  deps_.metrics->RecordRpc("WatchMap", GrpcCodeName(s.error_code()), 0);
  return NewWatchReactor(deps_.watch, request->map_id(), s);
}

}  // namespace dpnav::server
