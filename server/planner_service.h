// dpnav.v1.PathPlanner on gRPC's callback API.
//
// Each RPC's reactor only validates the request (cheap, map-independent
// checks), records it (`--record`) and hands a job to a pool, then returns:
// no reactor ever blocks. PlanPath, PlanPaths, ValidatePath (and Ping with
// via_pool) run on the planning pool; RegisterMap, GetMap, ListMaps and
// DeleteMap on the admin pool, because they may prepare maps or touch the
// store. The worker looks the map up (MapRegistry::Acquire), plans with a
// StopCondition bound to the call's deadline and to a cancel flag that the
// reactor's OnCancel() sets, and calls Finish().
//
// Status codes: see status_mapping.h and README "Status codes".
//
// Thread-safe (gRPC calls it from many threads).
#ifndef DPNAV_SERVER_PLANNER_SERVICE_H_
#define DPNAV_SERVER_PLANNER_SERVICE_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "absl/functional/function_ref.h"
#include "core/planning/plan_types.h"
#include "dpnav/v1/dpnav.grpc.pb.h"
#include "server/bearer_auth.h"
#include "server/map_codec.h"
#include "server/map_registry.h"
#include "server/metrics.h"
#include "server/request_recorder.h"
#include "server/worker_pool.h"

namespace dpnav::server {

class MapWatchHub;
class ReservationBook;

struct ServiceLimits {
  int max_batch = 1000;             // PlanPaths queries per call.
  size_t max_path_points = 100000;  // ValidatePath points per call.
  MapLimits map;
};

class PlannerService final : public v1::PathPlanner::CallbackService {
 public:
  enum class State { kStarting, kServing, kDraining };

  struct Deps {
    MapRegistry* registry = nullptr;
    WorkerPool* plan_pool = nullptr;
    WorkerPool* admin_pool = nullptr;
    Metrics* metrics = nullptr;
    RequestRecorder* recorder = nullptr;  // Null: not recording.
    MapWatchHub* watch = nullptr;         // Null: WatchMap is UNIMPLEMENTED.
    std::string auth_token;               // Empty: no token needed.
    bool auth_all_rpcs = false;           // Token on every RPC, not only mutating ones.
    std::string server_id;
    ServiceLimits limits;
  };

  explicit PlannerService(Deps deps);
  ~PlannerService() override;

  void SetState(State state) { state_.store(state); }
  // Set before the state first becomes kServing (Ping reads it after
  // checking the state, which orders the two).
  void set_server_id(std::string id) { deps_.server_id = std::move(id); }
  State state() const { return state_.load(); }
  // RPCs of this service between arrival and OnDone (answered or not).
  int calls_in_flight() const { return calls_in_flight_.load(); }

  grpc::ServerUnaryReactor* RegisterMap(grpc::CallbackServerContext* ctx,
                                        const v1::RegisterMapRequest* request,
                                        v1::RegisterMapResponse* response) override;
  grpc::ServerUnaryReactor* GetMap(grpc::CallbackServerContext* ctx,
                                   const v1::GetMapRequest* request,
                                   v1::GetMapResponse* response) override;
  grpc::ServerUnaryReactor* ListMaps(grpc::CallbackServerContext* ctx,
                                     const v1::ListMapsRequest* request,
                                     v1::ListMapsResponse* response) override;
  grpc::ServerUnaryReactor* DeleteMap(grpc::CallbackServerContext* ctx,
                                      const v1::DeleteMapRequest* request,
                                      v1::DeleteMapResponse* response) override;
  grpc::ServerUnaryReactor* PlanPath(grpc::CallbackServerContext* ctx,
                                     const v1::PlanPathRequest* request,
                                     v1::PlanPathResponse* response) override;
  grpc::ServerUnaryReactor* PlanPaths(grpc::CallbackServerContext* ctx,
                                      const v1::PlanPathsRequest* request,
                                      v1::PlanPathsResponse* response) override;
  grpc::ServerUnaryReactor* ValidatePath(grpc::CallbackServerContext* ctx,
                                         const v1::ValidatePathRequest* request,
                                         v1::ValidatePathResponse* response) override;
  grpc::ServerUnaryReactor* Ping(grpc::CallbackServerContext* ctx, const v1::PingRequest* request,
                                 v1::PingResponse* response) override;
  // On the planning pool; the work is server/render_handler.h.
  grpc::ServerUnaryReactor* RenderPath(grpc::CallbackServerContext* ctx,
                                       const v1::RenderPathRequest* request,
                                       v1::RenderPathResponse* response) override;
  // On the admin pool: the edit applied, the version prepared and stored
  // (MapRegistry::Update).
  grpc::ServerUnaryReactor* UpdateMap(grpc::CallbackServerContext* ctx,
                                      const v1::UpdateMapRequest* request,
                                      v1::UpdateMapResponse* response) override;
  // A stream fed by deps_.watch (server/map_watch.h); never blocks.
  grpc::ServerWriteReactor<v1::WatchMapEvent>* WatchMap(
      grpc::CallbackServerContext* ctx, const v1::WatchMapRequest* request) override;
  // On the planning pool; the work is server/fleet_service.h.
  grpc::ServerUnaryReactor* PlanFleet(grpc::CallbackServerContext* ctx,
                                      const v1::PlanFleetRequest* request,
                                      v1::PlanFleetResponse* response) override;
  // Ends a reservation (server/reservations.h); on the RPC thread (a map
  // lookup under one mutex).
  grpc::ServerUnaryReactor* ReleasePath(grpc::CallbackServerContext* ctx,
                                        const v1::ReleasePathRequest* request,
                                        v1::ReleasePathResponse* response) override;

 private:
  class Call;
  grpc::Status CheckServing() const;
  // The bearer token when the call needs one (`mutating`, or every call with
  // auth_all_rpcs), then CheckServing().
  grpc::Status Admit(const grpc::CallbackServerContext& ctx, bool mutating) const;
  // Runs `work` on `pool` for `call`, answering CANCELLED / DEADLINE_EXCEEDED
  // / RESOURCE_EXHAUSTED itself when the job cannot run.
  void Enqueue(WorkerPool* pool, Call* call, std::function<void()> work);

  // A plan job, PlanPath's (one query) or PlanPaths' (a batch): queue wait
  // recorded, the map acquired once, each query planned under the call's
  // stop condition (PlanQuery in the .cc), one Reply().
  struct PlanJob {
    const std::string& map_id;
    const v1::PlanOptions& options;
    int size;    // Queries.
    bool batch;  // PlanPaths: per-query faults are outcomes, not RPC errors.
    absl::FunctionRef<PlanRequest(int k)> query;
    absl::FunctionRef<v1::PlanPathResponse*(int k)> result;  // Called once per k, in order.
    // A batch item's own faults (a NaN point): that item's INVALID_ARGUMENT.
    absl::FunctionRef<absl::Status(int k)> check;
  };
  void RunPlanJob(Call* call, const PlanJob& job);
  void RunPlanPath(Call* call, const v1::PlanPathRequest* request, v1::PlanPathResponse* response);
  void RunPlanPaths(Call* call, const v1::PlanPathsRequest* request,
                    v1::PlanPathsResponse* response);
  void RunValidatePath(Call* call, const v1::ValidatePathRequest* request,
                       v1::ValidatePathResponse* response);
  void RunRegisterMap(Call* call, const v1::RegisterMapRequest* request,
                      v1::RegisterMapResponse* response);

  // Each call's request and response on one protobuf arena (see the .cc).
  template <typename Request, typename Response>
  class ArenaAllocator;
  std::unique_ptr<ArenaAllocator<v1::PlanPathRequest, v1::PlanPathResponse>> plan_path_messages_;
  std::unique_ptr<ArenaAllocator<v1::PlanPathsRequest, v1::PlanPathsResponse>> plan_paths_messages_;

  Deps deps_;
  BearerAuth auth_;
  // PlanPath's `reserve` paths, per map id (server/reservations.h).
  std::unique_ptr<ReservationBook> reservations_;
  std::atomic<State> state_{State::kStarting};
  std::atomic<int> calls_in_flight_{0};
};

// Conversions used by the service (exposed for tests).
void ToProtoInfo(const MapSummary& summary, v1::MapInfo* info);

// PlanPath's work once the prepared map is in hand (the request already
// passed CheckPlanPath): DP options against the map, Plan(), the response.
// Returns the RPC status; `metrics` may be null. Exposed for the request
// fuzzer (tests/fuzz), which runs it without a reactor.
grpc::Status PlanPathOnMap(const PreparedMap& prepared, const v1::PlanPathRequest& request,
                           const StopCondition& stop, int64_t queue_us, Metrics* metrics,
                           v1::PlanPathResponse* response);

}  // namespace dpnav::server

#endif  // DPNAV_SERVER_PLANNER_SERVICE_H_
