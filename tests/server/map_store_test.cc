// Unit tests of server/map_store: the store's file format and directory
// (write, read, list, remove; torn and corrupt files are data loss).
#include "server/map_store.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/map_codec.h"
#include "tests/server/map_codec_test_util.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using testing::GridMap;
using testing::MustDecode;
using testing::RectWorldMap;

StoredMap Stored(const v1::Map& m) {
  const CanonicalMap c = MustDecode(m);
  StoredMap s;
  s.id = c.id;
  s.options = c.options;
  s.map = c.map;
  s.stats.raster_width = 12;
  s.stats.skeleton_vertices = 5;
  s.registered_unix_ms = 1234;
  return s;
}

TEST(MapStore, WritesReadsListsAndRemoves) {
  const std::string dir = testing::TempDir("store");
  auto store = MapStore::Open(dir + "/sub");
  ASSERT_TRUE(store.ok()) << store.status();
  const StoredMap a = Stored(RectWorldMap());
  const StoredMap b = Stored(GridMap());
  ASSERT_TRUE((*store)->Put(a).ok());
  ASSERT_TRUE((*store)->Put(b).ok());
  ASSERT_TRUE((*store)->Put(a).ok());  // Replacing is fine.
  std::vector<std::string> ids = {a.id, b.id};
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ((*store)->ListIds(), ids);
  auto back = (*store)->Get(a.id);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->id, a.id);
  EXPECT_EQ(MapName(*back->map), "wall");
  EXPECT_EQ(back->stats.raster_width, 12);
  EXPECT_EQ(back->stats.skeleton_vertices, 5u);
  EXPECT_EQ(back->registered_unix_ms, 1234);
  EXPECT_EQ(EncodeCanonicalMap(*back->map), EncodeCanonicalMap(*a.map));
  EXPECT_TRUE((*store)->Remove(a.id).ok());
  EXPECT_TRUE(absl::IsNotFound((*store)->Remove(a.id)));
  EXPECT_TRUE(absl::IsNotFound((*store)->Get(a.id).status()));
  EXPECT_FALSE((*store)->Contains(a.id));
  // No temporary files are left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir + "/sub")) {
    EXPECT_EQ(e.path().extension(), ".dpmap") << e.path();
  }
}

TEST(MapStore, DetectsTornAndCorruptFiles) {
  const std::string dir = testing::TempDir("store_corrupt");
  auto store = MapStore::Open(dir);
  ASSERT_TRUE(store.ok());
  const StoredMap a = Stored(testing::RandomRectWorld(50, 1));
  const std::string bytes = MapStore::EncodeFile(a);
  ASSERT_TRUE(MapStore::DecodeFile(bytes).ok());
  // Every truncation is detected.
  for (size_t n : {size_t{0}, size_t{7}, size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
    EXPECT_EQ(MapStore::DecodeFile(bytes.substr(0, n)).status().code(), absl::StatusCode::kDataLoss)
        << n;
  }
  // So is every single flipped byte (sampled).
  for (size_t k = 0; k < bytes.size(); k += 97) {
    std::string bad = bytes;
    bad[k] ^= 0x20;
    EXPECT_EQ(MapStore::DecodeFile(bad).status().code(), absl::StatusCode::kDataLoss) << k;
  }
  // A valid file under another map's name is refused too.
  const StoredMap b = Stored(GridMap());
  std::ofstream((*store)->PathOf(b.id), std::ios::binary) << bytes;
  EXPECT_EQ((*store)->Get(b.id).status().code(), absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace dpnav::server
