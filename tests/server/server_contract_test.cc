// The service's contract as an outside client written from the proto meets
// it, against an in-process server on loopback: what comes from a request is
// escaped before it reaches a status message or a log line, reflection
// answers both v1 and v1alpha, the bearer token can guard every RPC, a batch
// gives each item its own outcome, ValidatePath says whether its index is a
// point or a segment, MapInfo.kind tells MovingAI from ROS grids, and a map's
// declared size is refused before its body is read.
#include <cmath>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/descriptor.pb.h"
#include "grpc/reflection/v1/reflection.grpc.pb.h"
#include "grpcpp/impl/rpc_method.h"
#include "grpcpp/support/sync_stream.h"
#include "gtest/gtest.h"
#include "spdlog/sinks/ostream_sink.h"
#include "spdlog/spdlog.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

using C = grpc::StatusCode;

// Every byte is printable ASCII: valid UTF-8 and one line.
bool IsOneLineOfPrintableAscii(absl::string_view text) {
  for (char c : text) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

// Sends the process's log to a string while alive.
class CapturedLog {
 public:
  CapturedLog() : previous_(spdlog::default_logger()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    auto logger = std::make_shared<spdlog::logger>("captured", sink);
    logger->set_level(spdlog::level::debug);
    spdlog::set_default_logger(logger);
  }
  ~CapturedLog() { spdlog::set_default_logger(previous_); }
  std::string text() {
    spdlog::default_logger()->flush();
    return out_.str();
  }

 private:
  std::shared_ptr<spdlog::logger> previous_;
  std::ostringstream out_;
};

TEST(ServerContract, RequestBytesAreEscapedInStatusMessagesAndLogs) {
  CapturedLog log;
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  // A map file that opens with invalid UTF-8 and a line of its own.
  const std::string forged = "\xc3\x28\xff\nFORGED log line\r\n{\"width\": ";
  v1::Map bad;
  bad.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_RECT_WORLD_JSON);
  bad.mutable_encoded()->set_data(forged);
  v1::RegisterMapResponse resp;
  const grpc::Status s = Register(*stub, bad, &resp);
  EXPECT_EQ(s.error_code(), C::INVALID_ARGUMENT);
  EXPECT_FALSE(s.error_message().empty());
  EXPECT_TRUE(IsOneLineOfPrintableAscii(s.error_message())) << s.error_message();

  // A valid map whose name holds a newline and a control byte.
  v1::Map named = RectWorldMap("ok\nFORGED name line\x1b[31m");
  ASSERT_TRUE(Register(*stub, named, &resp).ok());

  // A map id with a newline in it (refused as malformed).
  v1::GetMapRequest get;
  get.set_map_id("m_\nFORGED id line");
  v1::GetMapResponse got;
  auto ctx = Ctx();
  const grpc::Status g = stub->GetMap(ctx.get(), get, &got);
  EXPECT_EQ(g.error_code(), C::INVALID_ARGUMENT);
  EXPECT_TRUE(IsOneLineOfPrintableAscii(g.error_message())) << g.error_message();

  server->Shutdown();
  const std::string text = log.text();
  ASSERT_FALSE(text.empty());
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    EXPECT_FALSE(absl::StartsWith(line, "FORGED")) << "a forged log line: " << line;
    EXPECT_TRUE(IsOneLineOfPrintableAscii(line)) << line;
  }
  EXPECT_TRUE(absl::StrContains(text, "ok\\nFORGED name line\\x1b[31m")) << text;
}

namespace rv1 = grpc::reflection::v1;

// One reflection stream on `method`: sends each request, reads one answer
// for each. The v1alpha messages are the v1 ones field for field, so the v1
// types speak both.
std::vector<rv1::ServerReflectionResponse> Reflect(
    grpc::Channel* channel, const std::string& method,
    const std::vector<rv1::ServerReflectionRequest>& requests, grpc::Status* status) {
  auto ctx = Ctx();
  const grpc::internal::RpcMethod rpc(method.c_str(), grpc::internal::RpcMethod::BIDI_STREAMING);
  std::unique_ptr<
      grpc::ClientReaderWriter<rv1::ServerReflectionRequest, rv1::ServerReflectionResponse>>
      stream(grpc::internal::ClientReaderWriterFactory<
             rv1::ServerReflectionRequest, rv1::ServerReflectionResponse>::Create(channel, rpc,
                                                                                  ctx.get()));
  std::vector<rv1::ServerReflectionResponse> out;
  for (const auto& r : requests) {
    if (!stream->Write(r)) break;
    rv1::ServerReflectionResponse resp;
    if (!stream->Read(&resp)) break;
    out.push_back(resp);
  }
  stream->WritesDone();
  *status = stream->Finish();
  return out;
}

TEST(ServerContract, ReflectionAnswersV1AndV1Alpha) {
  auto server = StartServer(TestOptions());
  auto channel = Channel(server->address());
  std::vector<rv1::ServerReflectionRequest> requests(3);
  requests[0].set_list_services("*");
  requests[1].set_file_containing_symbol("dpnav.v1.PathPlanner");
  requests[2].set_file_containing_symbol("dpnav.v1.NoSuchThing");
  for (const std::string method :
       {"/grpc.reflection.v1.ServerReflection/ServerReflectionInfo",
        "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo"}) {
    SCOPED_TRACE(method);
    grpc::Status status;
    const auto answers = Reflect(channel.get(), method, requests, &status);
    ASSERT_TRUE(status.ok()) << status.error_code() << " " << status.error_message();
    ASSERT_EQ(answers.size(), 3u);
    std::vector<std::string> services;
    for (const auto& s : answers[0].list_services_response().service())
      services.push_back(s.name());
    EXPECT_NE(std::find(services.begin(), services.end(), "dpnav.v1.PathPlanner"), services.end());
    EXPECT_NE(std::find(services.begin(), services.end(), "grpc.reflection.v1.ServerReflection"),
              services.end());
    ASSERT_TRUE(answers[1].has_file_descriptor_response()) << answers[1].DebugString();
    bool found = false;
    for (const std::string& bytes : answers[1].file_descriptor_response().file_descriptor_proto()) {
      google::protobuf::FileDescriptorProto file;
      ASSERT_TRUE(file.ParseFromString(bytes));
      if (file.name() != "dpnav/v1/dpnav.proto") continue;
      found = true;
      ASSERT_GE(file.service_size(), 1);
      EXPECT_EQ(file.service(0).name(), "PathPlanner");
    }
    EXPECT_TRUE(found);
    ASSERT_TRUE(answers[2].has_error_response());
    EXPECT_EQ(answers[2].error_response().error_code(), static_cast<int>(C::NOT_FOUND));
  }
}

// Every PathPlanner RPC, called with `token` (empty: no metadata); the codes.
std::vector<std::pair<std::string, grpc::StatusCode>> CallEveryRpc(v1::PathPlanner::Stub& stub,
                                                                   const std::string& map_id,
                                                                   const std::string& token) {
  auto ctx = [&] {
    auto c = Ctx();
    if (!token.empty()) c->AddMetadata("authorization", "Bearer " + token);
    return c;
  };
  std::vector<std::pair<std::string, grpc::StatusCode>> codes;
  {
    v1::RegisterMapRequest req;
    *req.mutable_map() = GridMap();
    v1::RegisterMapResponse resp;
    codes.emplace_back("RegisterMap", stub.RegisterMap(ctx().get(), req, &resp).error_code());
  }
  {
    v1::GetMapRequest req;
    req.set_map_id(map_id);
    v1::GetMapResponse resp;
    codes.emplace_back("GetMap", stub.GetMap(ctx().get(), req, &resp).error_code());
  }
  {
    v1::ListMapsResponse resp;
    codes.emplace_back("ListMaps", stub.ListMaps(ctx().get(), {}, &resp).error_code());
  }
  {
    v1::PlanPathResponse resp;
    codes.emplace_back(
        "PlanPath",
        stub.PlanPath(ctx().get(), PlanRequest(map_id, P(10, 50), P(90, 50)), &resp).error_code());
  }
  {
    v1::PlanPathsRequest req;
    req.set_map_id(map_id);
    *req.add_queries()->mutable_start() = P(10, 50);
    *req.mutable_queries(0)->mutable_goal() = P(90, 50);
    v1::PlanPathsResponse resp;
    codes.emplace_back("PlanPaths", stub.PlanPaths(ctx().get(), req, &resp).error_code());
  }
  {
    v1::ValidatePathRequest req;
    req.set_map_id(map_id);
    *req.add_path() = P(10, 10);
    *req.add_path() = P(90, 10);
    v1::ValidatePathResponse resp;
    codes.emplace_back("ValidatePath", stub.ValidatePath(ctx().get(), req, &resp).error_code());
  }
  {
    v1::PingResponse resp;
    codes.emplace_back("Ping", stub.Ping(ctx().get(), {}, &resp).error_code());
  }
  {
    v1::RenderPathRequest req;
    req.set_map_id(map_id);
    *req.mutable_start() = P(10, 50);
    *req.mutable_goal() = P(90, 50);
    v1::RenderPathResponse resp;
    codes.emplace_back("RenderPath", stub.RenderPath(ctx().get(), req, &resp).error_code());
  }
  {
    v1::UpdateMapRequest req;
    req.set_map_id(map_id);
    v1::Rectangle* box = req.add_block();
    box->set_min_x(1);
    box->set_min_y(1);
    box->set_max_x(2);
    box->set_max_y(2);
    v1::UpdateMapResponse resp;
    codes.emplace_back("UpdateMap", stub.UpdateMap(ctx().get(), req, &resp).error_code());
  }
  {
    // A stream: OK once its first event (KIND_WATCHING) arrives.
    v1::WatchMapRequest req;
    req.set_map_id(map_id);
    auto c = ctx();
    auto reader = stub.WatchMap(c.get(), req);
    v1::WatchMapEvent event;
    if (reader->Read(&event)) {
      codes.emplace_back("WatchMap", C::OK);
      c->TryCancel();
      (void)reader->Finish();
    } else {
      codes.emplace_back("WatchMap", reader->Finish().error_code());
    }
  }
  {
    v1::DeleteMapRequest req;
    req.set_map_id(map_id);
    v1::DeleteMapResponse resp;
    codes.emplace_back("DeleteMap", stub.DeleteMap(ctx().get(), req, &resp).error_code());
  }
  return codes;
}

TEST(ServerContract, AuthTokenCanGuardEveryRpc) {
  ServerOptions o = TestOptions();
  o.auth_token = "s3cret";
  o.auth_all_rpcs = true;
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::RegisterMapRequest reg;
  *reg.mutable_map() = RectWorldMap();
  v1::RegisterMapResponse registered;
  {
    auto ctx = Ctx();
    ctx->AddMetadata("authorization", "Bearer s3cret");
    ASSERT_TRUE(stub->RegisterMap(ctx.get(), reg, &registered).ok());
  }
  for (const std::string token : {"", "wrong"}) {
    const auto codes = CallEveryRpc(*stub, registered.map_id(), token);
    ASSERT_EQ(codes.size(), 11u);
    for (const auto& [rpc, code] : codes) {
      EXPECT_EQ(code, C::UNAUTHENTICATED) << rpc << " with token '" << token << "'";
    }
  }
  for (const auto& [rpc, code] : CallEveryRpc(*stub, registered.map_id(), "s3cret")) {
    EXPECT_EQ(code, C::OK) << rpc;
  }
  // Health checks stay open (probes carry no token).
  EXPECT_EQ(Health(server->address(), ""), grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST(ServerContract, WithoutAuthAllRpcsOnlyMutatingRpcsNeedTheToken) {
  ServerOptions o = TestOptions();
  o.auth_token = "s3cret";
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::RegisterMapRequest reg;
  *reg.mutable_map() = RectWorldMap();
  v1::RegisterMapResponse registered;
  {
    auto ctx = Ctx();
    ctx->AddMetadata("authorization", "Bearer s3cret");
    ASSERT_TRUE(stub->RegisterMap(ctx.get(), reg, &registered).ok());
  }
  for (const auto& [rpc, code] : CallEveryRpc(*stub, registered.map_id(), "")) {
    const bool mutating = rpc == "RegisterMap" || rpc == "DeleteMap" || rpc == "UpdateMap";
    EXPECT_EQ(code, mutating ? C::UNAUTHENTICATED : C::OK) << rpc;
  }
}

v1::PlanPathsRequest WallBatch(const std::string& id, int n) {
  v1::PlanPathsRequest req;
  req.set_map_id(id);
  req.mutable_options()->set_planner(v1::PLANNER_VISIBILITY);
  for (int k = 0; k < n; ++k) {
    v1::PlanQuery* q = req.add_queries();
    *q->mutable_start() = P(10, 10 + k % 80);
    *q->mutable_goal() = P(90, 90 - k % 80);
  }
  return req;
}

TEST(ServerContract, BatchItemsHaveTheirOwnOutcomes) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathsRequest req = WallBatch(id, 4);
  req.mutable_queries(1)->mutable_goal()->set_x(std::nan(""));
  req.mutable_queries(3)->mutable_start()->set_y(INFINITY);
  v1::PlanPathsResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub->PlanPaths(ctx.get(), req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  ASSERT_EQ(resp.results_size(), 4);
  EXPECT_EQ(resp.results(0).outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(resp.results(1).outcome(), v1::OUTCOME_INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(resp.results(1).message(), "queries[1].goal"))
      << resp.results(1).message();
  EXPECT_EQ(resp.results(1).path_size(), 0);
  EXPECT_EQ(resp.results(2).outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(resp.results(3).outcome(), v1::OUTCOME_INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(resp.results(3).message(), "queries[3].start"));
  // Request-level faults stay request-level.
  v1::PlanPathsRequest bad_options = WallBatch(id, 2);
  bad_options.mutable_options()->set_goal_tolerance(std::nan(""));
  auto ctx2 = Ctx();
  EXPECT_EQ(stub->PlanPaths(ctx2.get(), bad_options, &resp).error_code(), C::INVALID_ARGUMENT);
}

// A deadline that comes mid-batch keeps what was planned: the server stops
// a little before the deadline and answers OK, the items it did not reach
// OUTCOME_DEADLINE_EXCEEDED.
TEST(ServerContract, ADeadlineMidBatchKeepsThePlannedItems) {
  ServerOptions o = TestOptions();
  o.workers = 1;
  // Far more than a second's planning (the paper's DP, up to 1000
  // iterations a query), with a reply small enough to send in the margin.
  constexpr int kQueries = 3000;
  o.max_batch = kQueries;
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::RegisterMapRequest reg;
  *reg.mutable_map() = RandomRectWorld(120, 2026, "slow");
  reg.mutable_options()->set_raster_resolution(40);
  v1::RegisterMapResponse registered;
  {
    auto ctx = Ctx(absl::Seconds(60));
    ASSERT_TRUE(stub->RegisterMap(ctx.get(), reg, &registered).ok());
  }
  v1::PlanPathsRequest req;
  req.set_map_id(registered.map_id());
  req.mutable_options()->set_planner(v1::PLANNER_DP);
  for (int k = 0; k < kQueries; ++k) {
    v1::PlanQuery* q = req.add_queries();
    *q->mutable_start() = P(5 + k % 50, 5);
    *q->mutable_goal() = P(12990 - k % 50, 9990);
  }
  v1::PlanPathsResponse resp;
  auto ctx = Ctx(absl::Seconds(1));
  const absl::Time t0 = absl::Now();
  const grpc::Status s = stub->PlanPaths(ctx.get(), req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message() << " after " << absl::Now() - t0
                      << " " << server->metrics().Render();
  ASSERT_EQ(resp.results_size(), kQueries);
  int planned = 0, expired = 0;
  for (const auto& r : resp.results()) {
    if (r.outcome() == v1::OUTCOME_DEADLINE_EXCEEDED) {
      ++expired;
    } else {
      EXPECT_EQ(expired, 0) << "a planned item after an expired one";
      ++planned;
    }
  }
  EXPECT_GT(planned, 0);
  EXPECT_GT(expired, 0);
  EXPECT_EQ(resp.results(kQueries - 1).outcome(), v1::OUTCOME_DEADLINE_EXCEEDED);
  EXPECT_TRUE(absl::StrContains(resp.results(kQueries - 1).message(), "deadline"));
}

TEST(ServerContract, MapKindTellsEveryFormatApart) {
  const std::string dir = TempDir("contract_kind");
  ServerOptions o = TestOptions();
  o.map_store = dir;
  struct Want {
    v1::Map map;
    v1::MapKind kind;
    std::string legacy;
  };
  // Four different maps (the id ignores the format: MovingAiMap() is
  // GridMap() cell for cell, so it would be "already registered").
  v1::Map movingai;
  movingai.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_MOVINGAI);
  movingai.mutable_encoded()->set_data(
      "type octile\nheight 3\nwidth 5\nmap\n..@..\n..@..\n.....\n");
  const std::vector<Want> wants = {
      {RectWorldMap(), v1::MAP_KIND_RECT_WORLD, "rect_world"},
      {GridMap(), v1::MAP_KIND_OCCUPANCY_GRID, "grid"},
      {movingai, v1::MAP_KIND_MOVINGAI, "grid"},
      {RosMap(), v1::MAP_KIND_ROS, "grid"},
  };
  std::vector<std::string> ids;
  {
    auto server = StartServer(o);
    auto stub = Stub(server->address());
    for (const Want& w : wants) {
      v1::RegisterMapResponse resp;
      ASSERT_TRUE(Register(*stub, w.map, &resp).ok()) << w.map.name();
      ids.push_back(resp.map_id());
      EXPECT_FALSE(resp.already_registered());
      EXPECT_EQ(resp.info().map_kind(), w.kind) << w.map.name();
      EXPECT_EQ(resp.info().kind(), w.legacy) << w.map.name();
    }
  }
  // After a restart on the same store, from the files.
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  for (size_t k = 0; k < wants.size(); ++k) {
    v1::GetMapRequest req;
    req.set_map_id(ids[k]);
    v1::GetMapResponse resp;
    auto ctx = Ctx();
    ASSERT_TRUE(stub->GetMap(ctx.get(), req, &resp).ok());
    EXPECT_EQ(resp.info().map_kind(), wants[k].kind) << k;
  }
}

// The server's cell limit applies to the size a map's header declares: a
// MovingAI or PGM header over it is refused as RESOURCE_EXHAUSTED without
// reading the body (here there is none to read: parsing it would have said
// INVALID_ARGUMENT, truncated).
TEST(ServerContract, DeclaredSizeIsCheckedAgainstTheServersLimitBeforeTheBody) {
  ServerOptions o = TestOptions();
  o.max_map_cells = 1000;
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::RegisterMapResponse resp;
  v1::Map movingai;
  movingai.mutable_encoded()->set_format(v1::EncodedMap::FORMAT_MOVINGAI);
  movingai.mutable_encoded()->set_data("type octile\nheight 2000\nwidth 2000\nmap\n....\n");
  grpc::Status s = Register(*stub, movingai, &resp);
  EXPECT_EQ(s.error_code(), C::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_TRUE(absl::StrContains(s.error_message(), "1000")) << s.error_message();

  v1::Map ros = RosMap();
  ros.mutable_encoded()->set_image("P5\n2000 2000\n255\n");
  s = Register(*stub, ros, &resp);
  EXPECT_EQ(s.error_code(), C::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_TRUE(absl::StrContains(s.error_message(), "1000")) << s.error_message();
  // Under the limit, the same truncated bodies are malformed input.
  movingai.mutable_encoded()->set_data("type octile\nheight 20\nwidth 20\nmap\n....\n");
  EXPECT_EQ(Register(*stub, movingai, &resp).error_code(), C::INVALID_ARGUMENT);
}

// W x W is centred on each via point: an even W is refused, not run as W + 1.
TEST(ServerContract, EvenWindowIsRefused) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  for (const uint32_t w : {2u, 4u, 14u}) {
    v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP_PLUS);
    req.mutable_options()->set_window(w);
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    const grpc::Status s = stub->PlanPath(ctx.get(), req, &resp);
    EXPECT_EQ(s.error_code(), C::INVALID_ARGUMENT) << w;
    EXPECT_TRUE(absl::StrContains(s.error_message(), "odd")) << s.error_message();
  }
  for (const uint32_t w : {1u, 3u, 5u, 15u}) {
    v1::PlanPathRequest req = PlanRequest(id, P(10, 50), P(90, 50), v1::PLANNER_DP);
    req.mutable_options()->set_window(w);
    v1::PlanPathResponse resp;
    auto ctx = Ctx();
    EXPECT_TRUE(stub->PlanPath(ctx.get(), req, &resp).ok()) << w;
  }
}

v1::ValidatePathResponse ValidateOn(v1::PathPlanner::Stub& stub, const std::string& id,
                                    const std::vector<v1::Point>& path) {
  v1::ValidatePathRequest req;
  req.set_map_id(id);
  for (const v1::Point& p : path) *req.add_path() = p;
  v1::ValidatePathResponse resp;
  auto ctx = Ctx();
  const grpc::Status s = stub.ValidatePath(ctx.get(), req, &resp);
  EXPECT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
  return resp;
}

// PlanPath's answer for start == goal is a path ValidatePath accepts.
TEST(ServerContract, StartEqualsGoalPlansAPathThatValidates) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  for (const v1::Planner planner :
       {v1::PLANNER_DP_PLUS, v1::PLANNER_DP, v1::PLANNER_SKELETON, v1::PLANNER_VISIBILITY}) {
    v1::PlanPathResponse plan;
    auto ctx = Ctx();
    ASSERT_TRUE(
        stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 50), P(10, 50), planner), &plan).ok());
    ASSERT_EQ(plan.outcome(), v1::OUTCOME_OK) << planner;
    ASSERT_GE(plan.path_size(), 1);
    const v1::ValidatePathResponse v =
        ValidateOn(*stub, id, std::vector<v1::Point>(plan.path().begin(), plan.path().end()));
    EXPECT_TRUE(v.valid()) << planner << ": " << v.message();
    EXPECT_EQ(v.first_invalid_index(), -1);
    EXPECT_EQ(v.length(), 0);
  }
  // A one-point "path" inside the wall is invalid, at point 0.
  const v1::ValidatePathResponse in_wall = ValidateOn(*stub, id, {P(50, 50)});
  EXPECT_FALSE(in_wall.valid());
  EXPECT_EQ(in_wall.first_invalid_index(), 0);
  EXPECT_EQ(in_wall.first_invalid_element(), v1::ValidatePathResponse::INVALID_ELEMENT_POINT);
}

// first_invalid_index names a point or a segment; first_invalid_element says
// which.
TEST(ServerContract, ValidatePathSaysWhetherItsIndexIsAPointOrASegment) {
  auto server = StartServer(TestOptions());
  auto stub = Stub(server->address());
  const std::string id = MustRegister(*stub, RectWorldMap());
  const auto ok = ValidateOn(*stub, id, {P(10, 10), P(90, 10)});
  EXPECT_TRUE(ok.valid());
  EXPECT_EQ(ok.first_invalid_element(), v1::ValidatePathResponse::INVALID_ELEMENT_NONE);
  // Segment 1 (path[1] -> path[2]) crosses the wall; every point is free.
  const auto cut = ValidateOn(*stub, id, {P(10, 10), P(10, 50), P(90, 50)});
  EXPECT_EQ(cut.first_invalid_index(), 1);
  EXPECT_EQ(cut.first_invalid_element(), v1::ValidatePathResponse::INVALID_ELEMENT_SEGMENT);
  // Point 1 is inside the wall (and so is the segment reaching it: the point
  // is reported first).
  const auto in = ValidateOn(*stub, id, {P(10, 50), P(50, 50), P(90, 50)});
  EXPECT_EQ(in.first_invalid_index(), 1);
  EXPECT_EQ(in.first_invalid_element(), v1::ValidatePathResponse::INVALID_ELEMENT_POINT);
  // Point 2 is outside the map.
  const auto out = ValidateOn(*stub, id, {P(10, 10), P(20, 10), P(120, 10)});
  EXPECT_EQ(out.first_invalid_index(), 2);
  EXPECT_EQ(out.first_invalid_element(), v1::ValidatePathResponse::INVALID_ELEMENT_POINT);
}

// MapInfo's prepare_ms and bytes_held include the corner graph registration
// builds, and prepare_parts gives each part; the metrics count them by part.
TEST(ServerContract, PrepareFiguresIncludeTheCornerGraphAndGiveTheParts) {
  ServerOptions o = TestOptions();
  o.metrics_port = 0;
  auto server = StartServer(o);
  auto stub = Stub(server->address());
  v1::RegisterMapResponse resp;
  ASSERT_TRUE(Register(*stub, RandomRectWorld(300, 5), &resp).ok());
  const v1::MapInfo& info = resp.info();
  const v1::PrepareParts& parts = info.prepare_parts();
  EXPECT_GT(parts.skeleton_ms(), 0);
  EXPECT_GT(parts.corner_graph_ms(), 0) << "registration builds dp_plus's corner graph";
  EXPECT_GT(parts.corner_graph_bytes(), 0u);
  const double sum =
      parts.inflate_ms() + parts.raster_ms() + parts.skeleton_ms() + parts.corner_graph_ms();
  EXPECT_GE(info.prepare_ms(), sum * 0.999);
  EXPECT_LE(info.prepare_ms(), sum + 5.0) << "the parts leave out no real work";
  EXPECT_GT(info.bytes_held(), parts.corner_graph_bytes());
  // GetMap says the same.
  v1::GetMapRequest get;
  get.set_map_id(resp.map_id());
  v1::GetMapResponse got;
  auto ctx = Ctx();
  ASSERT_TRUE(stub->GetMap(ctx.get(), get, &got).ok());
  EXPECT_EQ(got.info().prepare_ms(), info.prepare_ms());
  EXPECT_EQ(got.info().prepare_parts().corner_graph_ms(), parts.corner_graph_ms());
  // The metrics, by part.
  const std::string text = HttpGet(server->metrics_port(), "/metrics");
  for (const char* part : {"inflate", "raster", "skeleton", "corner_graph"}) {
    EXPECT_TRUE(absl::StrContains(
        text, absl::StrCat("dpnav_map_preparation_seconds_total{part=\"", part, "\"}")))
        << part;
  }
}

}  // namespace
}  // namespace dpnav::server
