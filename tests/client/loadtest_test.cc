// dpnav-loadtest end to end against an in-process server on loopback: synth
// output (deterministic, free points), counts that add up, errors counted by
// status, the replay's timing, the open-loop rate, Ping floor runs, usage
// errors, and replaying the server's own --record file.
//
// Timing tolerance (stated in the README): a replay at --speed X sends its
// requests over the recorded span / X within max(15%, 100 ms), with a median
// send lag under 25 ms; an open loop at --rate R is sent at R within 20%.
// These bounds are loose on purpose (a shared 2-core machine, sanitizers).
#include <cmath>
#include <fstream>

#include "core/io/map_io.h"
#include "core/planning/collision.h"
#include "dpnav/client.h"
#include "dpnav/v1/record.pb.h"
#include "google/protobuf/util/delimited_message_util.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "server/server.h"
#include "tests/client/client_test_util.h"
#include "tests/client/replay_records.h"

namespace dpnav {
namespace {

using dpnav::testing::LoadtestBinary;
using dpnav::testing::ReadRecords;
using dpnav::testing::ReadWholeFile;
using dpnav::testing::RunCommand;
using dpnav::testing::SourcePath;
using dpnav::testing::TempDir;

const std::string kWarehouse = SourcePath("examples/maps/warehouse.json");

void WriteRecords(const std::string& path, const std::vector<v1::RecordedRequest>& records) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  for (const auto& r : records) google::protobuf::util::SerializeDelimitedToOstream(r, &out);
}

int64_t Sum(const nlohmann::json& counts) {
  int64_t s = 0;
  for (const auto& [k, v] : counts.items()) s += v.get<int64_t>();
  return s;
}

class LoadtestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server::ServerOptions options;
    options.record_path = dir_.File("server.record");
    server_ = dpnav::testing::StartLoopbackServer(options);
    ASSERT_NE(server_, nullptr);
    target_ = server_->address();
  }

  std::string Synth(int requests, int seed, std::vector<std::string> extra = {}) {
    const std::string out = dir_.File(absl::StrCat("synth-", requests, "-", seed, ".replay"));
    std::vector<std::string> argv = {LoadtestBinary(), "synth",
                                     "--map",          kWarehouse,
                                     "--requests",     absl::StrCat(requests),
                                     "--seed",         absl::StrCat(seed),
                                     "--out",          out};
    argv.insert(argv.end(), extra.begin(), extra.end());
    auto r = RunCommand(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  // Runs `dpnav-loadtest run` and returns its JSON report.
  nlohmann::json Run(const std::string& replay, std::vector<std::string> flags,
                     int expect_exit = 0) {
    const std::string json = dir_.File("report.json");
    std::remove(json.c_str());
    std::vector<std::string> argv = {LoadtestBinary(), "run",    "--target", target_,  "--replay",
                                     replay,           "--json", json,       "--quiet"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    auto r = RunCommand(argv, std::chrono::seconds(90));
    EXPECT_EQ(r.exit_code, expect_exit) << r.err;
    if (r.exit_code != 0) return nullptr;
    EXPECT_NE(r.out.find("throughput"), std::string::npos) << r.out;
    return nlohmann::json::parse(ReadWholeFile(json));
  }

  TempDir dir_;
  std::unique_ptr<server::Server> server_;
  std::string target_;
};

TEST_F(LoadtestTest, SynthIsDeterministicWithFreeStartsAndGoals) {
  const std::string a = Synth(200, 5);
  const std::string b = dir_.File("again.replay");
  auto r = RunCommand({LoadtestBinary(), "synth", "--map", kWarehouse, "--requests", "200",
                       "--seed", "5", "--out", b});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadWholeFile(a), ReadWholeFile(b));
  EXPECT_NE(ReadWholeFile(a), ReadWholeFile(Synth(200, 6)));

  auto records = ReadRecords(a);
  ASSERT_EQ(records.size(), 201u);
  ASSERT_TRUE(records[0].has_register_map());
  EXPECT_EQ(records[0].register_map().map().encoded().data(), ReadWholeFile(kWarehouse));
  auto map = ReadMapFile(kWarehouse);
  ASSERT_TRUE(map.ok()) << map.status();
  auto checker = MakeCollisionChecker(*map);
  int64_t last = 0;
  for (size_t i = 1; i < records.size(); ++i) {
    ASSERT_TRUE(records[i].has_plan_path());
    const auto& req = records[i].plan_path();
    EXPECT_TRUE(req.map_id().empty());
    EXPECT_TRUE(checker->PointFree(Vec2(req.start().x(), req.start().y())));
    EXPECT_TRUE(checker->PointFree(Vec2(req.goal().x(), req.goal().y())));
    EXPECT_GT(records[i].arrival_unix_nanos(), last);
    last = records[i].arrival_unix_nanos();
  }
}

TEST_F(LoadtestTest, ClosedLoopCountsAddUp) {
  const std::string replay = Synth(300, 1);
  nlohmann::json j = Run(replay, {"--concurrency", "8", "--connections", "2"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["mode"], "closed");
  EXPECT_EQ(j["requests"], 300);
  EXPECT_EQ(j["completed"], 300);
  EXPECT_EQ(j["ok"], 300);
  EXPECT_TRUE(j["errors"].empty()) << j["errors"];
  EXPECT_EQ(Sum(j["status"]), 300);
  EXPECT_EQ(Sum(j["outcomes"]), 300);  // One PlanPath outcome per OK reply.
  const auto& l = j["latency_us"];
  EXPECT_GT(l["min"].get<double>(), 0);
  EXPECT_LE(l["min"], l["p50"]);
  EXPECT_LE(l["p50"], l["p90"]);
  EXPECT_LE(l["p90"], l["p99"]);
  EXPECT_LE(l["p99"], l["p999"]);
  EXPECT_LE(l["p999"], l["max"]);
  EXPECT_GT(j["throughput_rps"].get<double>(), 0);
  EXPECT_TRUE(j["asked_rps"].is_null());
  // The replay's map was registered once, under the server's id.
  auto client = Client::Create(dpnav::testing::TargetOptions(target_));
  ASSERT_TRUE(client.ok());
  auto maps = (*client)->ListMaps();
  ASSERT_TRUE(maps.ok());
  ASSERT_EQ(maps->maps_size(), 1);
  EXPECT_EQ(maps->maps(0).name(), "warehouse");

  // --requests repeats the replay; --duration bounds by time.
  j = Run(replay, {"--concurrency", "4", "--requests", "450"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["requests"], 450);
  EXPECT_EQ(j["ok"], 450);
  j = Run(replay, {"--concurrency", "4", "--duration", "1"});
  ASSERT_FALSE(j.is_null());
  EXPECT_GE(j["duration_s"].get<double>(), 0.9);
  EXPECT_GT(j["requests"].get<int64_t>(), 0);
  EXPECT_EQ(j["ok"], j["requests"]);
}

TEST_F(LoadtestTest, ErrorsAreCountedByStatus) {
  // A header map with 30 good requests, 50 for an unknown map id and 20 with
  // a non-finite start.
  auto good = ReadRecords(Synth(30, 2));
  std::vector<v1::RecordedRequest> records = good;
  for (int i = 0; i < 50; ++i) {
    v1::RecordedRequest r = good[1 + i % 30];
    r.mutable_plan_path()->set_map_id("m_feedfacefeedfacefeedfacefeedface");
    records.push_back(r);
  }
  for (int i = 0; i < 20; ++i) {
    v1::RecordedRequest r = good[1 + i % 30];
    r.mutable_plan_path()->mutable_start()->set_x(std::nan(""));
    records.push_back(r);
  }
  const std::string replay = dir_.File("mixed.replay");
  WriteRecords(replay, records);
  nlohmann::json j = Run(replay, {"--concurrency", "4"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["requests"], 100);
  EXPECT_EQ(j["ok"], 30);
  EXPECT_EQ(j["errors"]["NOT_FOUND"], 50);
  EXPECT_EQ(j["errors"]["INVALID_ARGUMENT"], 20);
  EXPECT_EQ(Sum(j["errors"]) + j["ok"].get<int64_t>(), 100);
  EXPECT_EQ(j["status"]["OK"], 30);
}

TEST_F(LoadtestTest, ReplayFollowsTheRecordedTiming) {
  // 50 requests 20 ms apart: a 0.98 s span.
  const std::string replay = Synth(50, 3, {"--rate", "50", "--uniform"});
  for (double speed : {1.0, 4.0}) {
    nlohmann::json j = Run(replay, {"--speed", absl::StrCat(speed)});
    ASSERT_FALSE(j.is_null());
    EXPECT_EQ(j["mode"], "replay");
    EXPECT_EQ(j["requests"], 50);
    EXPECT_EQ(j["ok"], 50);
    const double intended = 0.98 / speed;
    EXPECT_NEAR(j["intended_span_s"].get<double>(), intended, 1e-3);
    const double sent = j["send_span_s"].get<double>();
    EXPECT_NEAR(sent, intended, std::max(0.15 * intended, 0.1)) << "speed " << speed;
    EXPECT_LT(j["send_lag_us"]["p50"].get<double>(), 25000) << j["send_lag_us"];
    EXPECT_NEAR(j["asked_rps"].get<double>(), 50 * speed, 0.01 * 50 * speed);
  }
}

TEST_F(LoadtestTest, OpenLoopSendsAtTheAskedRate) {
  const std::string replay = Synth(20, 4);
  nlohmann::json j = Run(replay, {"--rate", "200", "--requests", "150"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["mode"], "rate");
  EXPECT_EQ(j["requests"], 150);
  EXPECT_EQ(j["ok"], 150);
  EXPECT_EQ(j["asked_rps"], 200);
  EXPECT_NEAR(j["achieved_rps"].get<double>(), 200, 40);
}

TEST_F(LoadtestTest, EmptyRpcAndFloorRuns) {
  const std::string replay = Synth(20, 8);
  nlohmann::json j = Run(replay, {"--concurrency", "4", "--requests", "200", "--empty"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["ok"], 200);
  EXPECT_TRUE(j["outcomes"].empty());
  EXPECT_EQ(j["empty_rpc"], true);
  j = Run(replay, {"--concurrency", "4", "--requests", "100", "--floor", "--rounds", "2"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["requests"], 200);  // Two rounds of 100 PlanPath ...
  EXPECT_EQ(j["ok"], 200);
  EXPECT_EQ(j["floor"]["requests"], 200);  // ... and of 100 Ping.
  EXPECT_EQ(j["floor"]["ok"], 200);
  EXPECT_TRUE(j["floor"]["outcomes"].empty());
  EXPECT_GT(j["floor_ratio"]["throughput"].get<double>(), 0);
}

TEST_F(LoadtestTest, ReplaysTheServersRecording) {
  auto client = Client::Create(dpnav::testing::TargetOptions(target_));
  ASSERT_TRUE(client.ok());
  auto reg = (*client)->RegisterMapFile(kWarehouse);
  ASSERT_TRUE(reg.ok()) << reg.status();
  auto synth = ReadRecords(Synth(40, 9));
  for (size_t i = 1; i < synth.size(); ++i) {
    v1::PlanPathRequest req = synth[i].plan_path();
    req.set_map_id(reg->map_id());
    ASSERT_TRUE((*client)->PlanPath(req).ok());
  }
  const std::string recording = dir_.File("server.record");
  auto recorded = ReadRecords(recording);
  ASSERT_EQ(recorded.size(), 40u);
  nlohmann::json j = Run(recording, {"--speed", "10"});
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["requests"], 40);
  EXPECT_EQ(j["ok"], 40);
}

TEST_F(LoadtestTest, UsageErrors) {
  const std::string replay = Synth(5, 1);
  auto run = [&](std::vector<std::string> args) {
    args.insert(args.begin(), LoadtestBinary());
    return RunCommand(args);
  };
  auto r =
      run({"run", "--target", target_, "--replay", replay, "--rate", "5", "--concurrency", "2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exclusive"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(run({"run", "--replay", replay}).exit_code, 2);
  EXPECT_EQ(
      run({"run", "--target", target_, "--replay", replay, "--duration", "1", "--requests", "3"})
          .exit_code,
      2);
  EXPECT_EQ(run({"run", "--target", target_, "--replay", replay, "--rate", "-1"}).exit_code, 2);
  EXPECT_EQ(run({"run", "--target", target_, "--replay", dir_.File("missing")}).exit_code, 1);
  EXPECT_EQ(run({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(
      run({"synth", "--map", kWarehouse, "--requests", "0", "--seed", "1", "--out", dir_.File("x")})
          .exit_code,
      2);
  EXPECT_EQ(run({"synth", "--map", dir_.File("none.json"), "--requests", "3", "--seed", "1",
                 "--out", dir_.File("x")})
                .exit_code,
            1);
  // A torn replay file is reported, not crashed on.
  const std::string torn = dir_.File("torn.replay");
  std::string bytes = ReadWholeFile(replay);
  std::ofstream(torn, std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  r = run({"run", "--target", target_, "--replay", torn, "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("ends inside a record"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("requests    4"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace dpnav
