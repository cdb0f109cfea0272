// A crash loses no acknowledged map, repeated: a real dpnav-server process on loopback
// with a --map-store is killed (SIGKILL) at a random moment while clients
// stream RegisterMap calls of distinct small generated maps, then restarted
// on the same store, ten times per test case (two cases: 20 kills). After
// every restart:
//  - every map whose RegisterMap answered OK is listed (ListMaps), and no map
//    is listed that was never sent (no ghost from a temporary file);
//  - each map acknowledged in the cycle before, and each one in flight at the
//    kill that came back, is intact: its id is the content hash computed here,
//    GetMap gives its name, kind and bounds, PlanPath answers exactly what
//    core's planner answers on the map generated here, and ValidatePath sees
//    its first obstacle where it was generated;
//  - the server skipped no store file (writes are atomic: none is torn).
// A last restart checks every map of the case in full. The seed of the kill
// times is printed (DPNAV_CRASH_SEED=S repeats a run).
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "core/planning/planner.h"
#include "core/planning/prepared_map.h"
#include "gtest/gtest.h"
#include "server/map_codec.h"
#include "server/status_mapping.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

constexpr int kCyclesPerCase = 10;
constexpr int kStreams = 3;  // Concurrent RegisterMap streams (admin pool: 2).

std::string Addr(int port) { return absl::StrCat("127.0.0.1:", port); }

// Map k: a 100 x 100 world named "crash-k" with four boxes inside [10, 90]^2
// (the corners stay free for the query); distinct for distinct k.
v1::Map GeneratedMap(int k) {
  v1::Map m;
  m.set_name(absl::StrCat("crash-", k));
  v1::RectWorld* w = m.mutable_rect_world();
  w->set_width(100);
  w->set_height(100);
  std::mt19937 rng(static_cast<uint32_t>(k) * 2654435761u + 17);
  std::uniform_real_distribution<double> pos(10, 70), size(4, 20);
  for (int b = 0; b < 4; ++b) {
    v1::Rectangle* r = w->add_obstacles();
    r->set_min_x(pos(rng));
    r->set_min_y(pos(rng));
    r->set_max_x(r->min_x() + size(rng));
    r->set_max_y(r->min_y() + size(rng));
  }
  return m;
}

v1::PlanPathRequest Query(const std::string& id) {
  return PlanRequest(id, P(2, 2), P(98, 97), v1::PLANNER_VISIBILITY);
}

struct Expected {
  std::string id;
  v1::PlanOutcome outcome = v1::OUTCOME_UNSPECIFIED;
  double length = 0;
  int points = 0;
};

// The id of map k: its content hash, computed here.
std::string ExpectedId(int k) {
  auto canonical = DecodeRegistration(GeneratedMap(k), v1::PrepareOptions(), MapLimits());
  EXPECT_TRUE(canonical.ok()) << canonical.status();
  return canonical.ok() ? canonical->id : "";
}

// What the server must answer for map k, computed here with core.
Expected Compute(int k) {
  Expected e;
  auto canonical = DecodeRegistration(GeneratedMap(k), v1::PrepareOptions(), MapLimits());
  EXPECT_TRUE(canonical.ok()) << canonical.status();
  if (!canonical.ok()) return e;
  e.id = canonical->id;
  auto prepared = PreparedMap::Create(*canonical->map, ToPrepareOptions(canonical->options, 0));
  EXPECT_TRUE(prepared.ok()) << prepared.status();
  if (!prepared.ok()) return e;
  dpnav::PlanRequest request;
  request.start = {2, 2};
  request.goal = {98, 97};
  request.planner = PlannerKind::kVisibility;
  const PlanResult result = Plan(**prepared, request);
  e.outcome = ToProtoOutcome(result.outcome);
  e.length = result.length;
  e.points = static_cast<int>(result.path.size());
  return e;
}

// Checks that map k is intact on the server behind `stub`.
void ExpectIntact(v1::PathPlanner::Stub& stub, int k, const std::string& id) {
  SCOPED_TRACE(absl::StrCat("map ", k, " ", id));
  const Expected e = Compute(k);
  EXPECT_EQ(id, e.id) << "the id is not the content hash of the map sent";
  v1::GetMapRequest get;
  get.set_map_id(id);
  v1::GetMapResponse info;
  auto gc = Ctx(absl::Seconds(10));
  const grpc::Status gs = stub.GetMap(gc.get(), get, &info);
  ASSERT_TRUE(gs.ok()) << gs.error_code() << " " << gs.error_message();
  EXPECT_EQ(info.info().map_id(), id);
  EXPECT_EQ(info.info().name(), absl::StrCat("crash-", k));
  EXPECT_EQ(info.info().kind(), "rect_world");
  EXPECT_EQ(info.info().max_x(), 100);
  EXPECT_EQ(info.info().max_y(), 100);

  v1::PlanPathResponse plan;
  auto pc = Ctx(absl::Seconds(10));
  const grpc::Status ps = stub.PlanPath(pc.get(), Query(id), &plan);
  ASSERT_TRUE(ps.ok()) << ps.error_code() << " " << ps.error_message();
  EXPECT_EQ(plan.outcome(), e.outcome) << plan.message();
  EXPECT_NEAR(plan.length(), e.length, 1e-9 * (1 + e.length));
  EXPECT_EQ(plan.path_size(), e.points);

  // A segment across the middle of the first box collides; one along the
  // bottom of the world (below every box) is free.
  const v1::Rectangle box = GeneratedMap(k).rect_world().obstacles(0);
  const double cy = (box.min_y() + box.max_y()) / 2;
  v1::ValidatePathRequest through;
  through.set_map_id(id);
  *through.add_path() = P(box.min_x() - 1, cy);
  *through.add_path() = P(box.max_x() + 1, cy);
  v1::ValidatePathResponse vr;
  auto vc = Ctx(absl::Seconds(10));
  ASSERT_TRUE(stub.ValidatePath(vc.get(), through, &vr).ok());
  EXPECT_FALSE(vr.valid());
  // Segment 0, or point 1 when another box covers the far end.
  EXPECT_TRUE(vr.first_invalid_index() == 0 || vr.first_invalid_index() == 1)
      << vr.first_invalid_index();
  v1::ValidatePathRequest below;
  below.set_map_id(id);
  *below.add_path() = P(1, 5);
  *below.add_path() = P(99, 5);
  auto bc = Ctx(absl::Seconds(10));
  ASSERT_TRUE(stub.ValidatePath(bc.get(), below, &vr).ok());
  EXPECT_TRUE(vr.valid()) << vr.message();
}

uint64_t Seed() {
  const char* env = std::getenv("DPNAV_CRASH_SEED");
  uint64_t seed = 0;
  if (env != nullptr && absl::SimpleAtoi(env, &seed)) return seed;
  return std::random_device{}();
}

struct CaseTotals {
  int acknowledged = 0;
  int unanswered = 0;  // In flight at the kill, or sent after it.
  int unanswered_present = 0;
};

// Runs kCyclesPerCase kill -9 cycles with maps numbered from `first_map`.
void RunCycles(const std::string& label, int first_map) {
  const uint64_t seed = Seed();
  std::printf("[%s] kill-time seed %llu (DPNAV_CRASH_SEED repeats it)\n", label.c_str(),
              static_cast<unsigned long long>(seed));
  SCOPED_TRACE(absl::StrCat("DPNAV_CRASH_SEED=", seed));
  std::mt19937_64 rng(seed);
  const std::string dir = TempDir("crash_" + label);
  const std::string store = dir + "/store";

  std::map<std::string, int> acknowledged;              // id -> k, over every cycle.
  std::map<std::string, int> sent;                      // Every id that may exist -> k.
  std::vector<std::pair<std::string, int>> check_next;  // Full check after the restart.
  CaseTotals totals;
  int next_map = first_map;

  auto verify = [&](v1::PathPlanner::Stub& stub, const std::string& log) {
    v1::ListMapsResponse list;
    auto lc = Ctx(absl::Seconds(10));
    const grpc::Status ls = stub.ListMaps(lc.get(), {}, &list);
    ASSERT_TRUE(ls.ok()) << ls.error_message();
    std::set<std::string> present;
    for (const auto& m : list.maps()) {
      present.insert(m.map_id());
      EXPECT_TRUE(sent.count(m.map_id())) << "a map nobody registered: " << m.map_id();
    }
    for (const auto& [id, k] : acknowledged) {
      EXPECT_TRUE(present.count(id)) << "acknowledged map " << k << " " << id << " lost";
    }
    for (const auto& [id, k] : check_next) {
      if (!acknowledged.count(id)) {  // In flight at the kill: either way is fine ...
        if (!present.count(id)) continue;
        ++totals.unanswered_present;  // ... but when it is there, it is whole.
      }
      ExpectIntact(stub, k, id);
    }
    check_next.clear();
    EXPECT_FALSE(absl::StrContains(log, "skipping")) << log;
    EXPECT_FALSE(absl::StrContains(log, "corrupt")) << log;
  };

  for (int cycle = 0; cycle < kCyclesPerCase; ++cycle) {
    SCOPED_TRACE(absl::StrCat("cycle ", cycle));
    const std::string cycle_dir = dir + "/cycle" + std::to_string(cycle);
    fs::create_directories(cycle_dir);
    ServerProcess p({"--port=0", "--map-store=" + store, "--workers=1"}, {}, cycle_dir);
    const int port = p.WaitForPort();
    ASSERT_GT(port, 0) << p.Log();
    auto stub = Stub(Addr(port));
    verify(*stub, p.Log());
    if (::testing::Test::HasFatalFailure()) return;

    // Stream registrations; kill -9 at a random moment once one is answered.
    std::mutex mu;
    std::atomic<bool> stop{false};
    int cycle_acks = 0;
    std::vector<std::thread> streams;
    std::vector<std::pair<std::string, int>> this_cycle;  // Sent, with their k.
    for (int s = 0; s < kStreams; ++s) {
      streams.emplace_back([&] {
        while (!stop.load()) {
          int k;
          {
            std::lock_guard<std::mutex> lock(mu);
            k = next_map++;
          }
          const v1::Map map = GeneratedMap(k);
          const std::string id = ExpectedId(k);
          {
            std::lock_guard<std::mutex> lock(mu);
            sent[id] = k;
            this_cycle.emplace_back(id, k);
          }
          v1::RegisterMapRequest req;
          *req.mutable_map() = map;
          v1::RegisterMapResponse resp;
          auto ctx = Ctx(absl::Seconds(5));
          const grpc::Status st = stub->RegisterMap(ctx.get(), req, &resp);
          if (st.ok()) {
            std::lock_guard<std::mutex> lock(mu);
            EXPECT_EQ(resp.map_id(), id);
            acknowledged[resp.map_id()] = k;
            ++cycle_acks;
          } else if (!stop.load()) {
            // Only the kill may fail a registration (UNAVAILABLE once the
            // process is gone).
            EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE) << st.error_message();
            absl::SleepFor(absl::Milliseconds(2));
          }
        }
      });
    }
    const bool acked = WaitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mu);
          return cycle_acks >= 1;
        },
        absl::Seconds(20));
    EXPECT_TRUE(acked) << p.Log();
    absl::SleepFor(absl::Microseconds(std::uniform_int_distribution<int>(0, 300000)(rng)));
    p.Signal(SIGKILL);
    const int status = p.Wait();
    stop.store(true);
    for (auto& t : streams) t.join();
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status << "\n" << p.Log();
    totals.acknowledged += cycle_acks;
    for (const auto& [id, k] : this_cycle) {
      if (!acknowledged.count(id)) ++totals.unanswered;
    }
    check_next = std::move(this_cycle);
  }

  // The last restart: every map of the case, in full.
  fs::create_directories(dir + "/final");
  ServerProcess p({"--port=0", "--map-store=" + store}, {}, dir + "/final");
  const int port = p.WaitForPort();
  ASSERT_GT(port, 0) << p.Log();
  auto stub = Stub(Addr(port));
  verify(*stub, p.Log());
  for (const auto& [id, k] : acknowledged) ExpectIntact(*stub, k, id);
  EXPECT_GE(totals.acknowledged, kCyclesPerCase);
  std::printf(
      "[%s] %d kill -9 cycles: %d registrations acknowledged, all present and intact; %d "
      "unanswered (in flight at a kill or sent after it), %d of them stored whole, the rest "
      "absent\n",
      label.c_str(), kCyclesPerCase, totals.acknowledged, totals.unanswered,
      totals.unanswered_present);
  ::testing::Test::RecordProperty("kill_cycles", kCyclesPerCase);
  ::testing::Test::RecordProperty("acknowledged", totals.acknowledged);
}

TEST(ServerCrash, KillNineWhileRegisteringFirstTenCycles) { RunCycles("first", 0); }

TEST(ServerCrash, KillNineWhileRegisteringSecondTenCycles) { RunCycles("second", 1000000); }

}  // namespace
}  // namespace dpnav::server
