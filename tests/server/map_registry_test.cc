// Unit tests of server/map_registry: what a registration prepares.
#include "server/map_registry.h"

#include "gtest/gtest.h"
#include "tests/server/map_codec_test_util.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using testing::MustDecode;
using testing::RectWorldMap;

// dp_plus refines with the map's visibility graph; the registry builds it with
// the preparation, so the first PlanPath does not pay for it and the cache
// counts its bytes.
TEST(MapRegistry, PreparesTheRefinementGraphWithTheMap) {
  MapRegistry registry(MapRegistry::Options{});
  const CanonicalMap map = MustDecode(RectWorldMap());
  auto registration = registry.Register(map);
  ASSERT_TRUE(registration.ok()) << registration.status();
  auto prepared = registry.Acquire(map.id, std::nullopt);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  // Checked before anything here asks for the graph (that would build it).
  ASSERT_TRUE((*prepared)->visibility_built());
  // bytes_held counts the corner graph once it is built, as its own part too.
  const PrepareStats stats = (*prepared)->stats();
  EXPECT_EQ(stats.corner_graph_bytes, (*prepared)->visibility_if_built()->BytesHeld());
  EXPECT_GT(stats.bytes_held, stats.corner_graph_bytes);
  EXPECT_GT(stats.corner_graph_ms, 0);
  EXPECT_GE(registry.Stats().cache_bytes, stats.bytes_held);
  EXPECT_GT(registry.Stats().corner_graph_seconds, 0);
  EXPECT_NE((*prepared)->refinement_visibility().value_or(nullptr), nullptr);
}
}  // namespace
}  // namespace dpnav::server
