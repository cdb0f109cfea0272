// Unit tests of server/metrics: the Prometheus text the server exports.
#include "server/metrics.h"

#include <string>

#include "gtest/gtest.h"

namespace dpnav::server {
namespace {

TEST(ServerMetrics, RendersPrometheusText) {
  Metrics m;
  m.RecordRpc("PlanPath", "OK", 0.002);
  m.RecordRpc("PlanPath", "OK", 0.5);
  m.RecordRpc("PlanPath", "NOT_FOUND", 0.0001);
  m.RecordPlan("visibility", "OK", 0.001);
  m.AddCollector([](std::string* out) { AppendGauge(out, "dpnav_test_gauge", "A gauge.", 7); });
  const std::string text = m.Render();
  EXPECT_NE(text.find("dpnav_rpc_requests_total{method=\"PlanPath\",code=\"OK\"} 2\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("dpnav_rpc_requests_total{method=\"PlanPath\",code=\"NOT_FOUND\"} 1\n"),
            std::string::npos);
  EXPECT_NE(text.find("dpnav_rpc_latency_seconds_bucket{method=\"PlanPath\",le=\"0.0025\"} 2\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("dpnav_rpc_latency_seconds_bucket{method=\"PlanPath\",le=\"+Inf\"} 3\n"),
            std::string::npos);
  EXPECT_NE(text.find("dpnav_rpc_latency_seconds_count{method=\"PlanPath\"} 3\n"),
            std::string::npos);
  EXPECT_NE(text.find("dpnav_plans_total{planner=\"visibility\",outcome=\"OK\"} 1\n"),
            std::string::npos);
  EXPECT_NE(text.find("# TYPE dpnav_test_gauge gauge\ndpnav_test_gauge 7\n"), std::string::npos);
  EXPECT_EQ(m.RpcCount("PlanPath", "OK"), 2u);
}

}  // namespace
}  // namespace dpnav::server
