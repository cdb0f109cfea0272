// Unit tests of server/map_store: the store's file format and directory
// (write, read, list, remove; torn and corrupt files are data loss).
#include "server/map_store.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/map_codec.h"
#include "tests/server/map_codec_test_util.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using testing::GridMap;
using testing::MovingAiMap;
using testing::MustDecode;
using testing::RectWorldMap;

StoredMap Stored(const v1::Map& m) {
  const CanonicalMap c = MustDecode(m);
  StoredMap s;
  s.id = c.id;
  s.source = c.source;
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
  // So is every flipped bit pattern in every byte: the header (magic,
  // version, flags, length, the stored checksum) and the whole payload (id,
  // name, options, stats, registration time, map).
  size_t flips = 0;
  for (size_t k = 0; k < bytes.size(); ++k) {
    for (const char mask : {'\x01', '\x20', '\x80'}) {
      std::string bad = bytes;
      bad[k] ^= mask;
      ASSERT_EQ(MapStore::DecodeFile(bad).status().code(), absl::StatusCode::kDataLoss)
          << "byte " << k << " mask " << static_cast<int>(static_cast<unsigned char>(mask));
      ++flips;
    }
  }
  EXPECT_EQ(flips, 3 * bytes.size());
  // A valid file under another map's name is refused too.
  const StoredMap b = Stored(GridMap());
  std::ofstream((*store)->PathOf(b.id), std::ios::binary) << bytes;
  EXPECT_EQ((*store)->Get(b.id).status().code(), absl::StatusCode::kDataLoss);
}

// The header's flags word (bytes 12..15, little-endian) lies outside the
// checksum: a file with a flag no writer sets is refused, and so is one whose
// source-kind flag was cleared (its payload no longer parses).
TEST(MapStore, RefusesUnknownHeaderFlags) {
  const StoredMap a = Stored(GridMap());
  const std::string bytes = MapStore::EncodeFile(a);
  ASSERT_EQ(bytes.substr(0, 8), "DPNAVMS1");
  ASSERT_EQ(bytes.substr(12, 4), std::string("\x01\0\0\0", 4));
  for (int bit = 1; bit < 32; ++bit) {
    std::string bad = bytes;
    bad[12 + bit / 8] ^= static_cast<char>(1 << (bit % 8));
    const absl::Status s = MapStore::DecodeFile(bad).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kDataLoss) << bit;
    EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("flags")) << bit;
  }
  std::string cleared = bytes;
  cleared[12] = 0;
  EXPECT_EQ(MapStore::DecodeFile(cleared).status().code(), absl::StatusCode::kDataLoss);
}

// The source kind (MovingAI, ROS, ...) survives the store; files written
// before it was stored (flags 0, no kind byte) still read, as the kind their
// map's type implies.
TEST(MapStore, KeepsTheSourceKindAndReadsFilesWithoutIt) {
  StoredMap a = Stored(MovingAiMap());
  a.source = SourceKind::kMovingAi;
  auto back = MapStore::DecodeFile(MapStore::EncodeFile(a));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->source, SourceKind::kMovingAi);

  // The same file as the first format wrote it.
  const std::string bytes = MapStore::EncodeFile(a);
  // Without the extension (kind byte, four part times, corner-graph bytes).
  std::string payload = bytes.substr(56, bytes.size() - 56 - 41);
  std::string old = bytes.substr(0, 12) + std::string(4, '\0');
  const uint64_t n = payload.size();
  for (int k = 0; k < 8; ++k) old.push_back(static_cast<char>((n >> (8 * k)) & 0xff));
  old += Sha256(payload) + payload;
  auto read = MapStore::DecodeFile(old);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->source, SourceKind::kOccupancyGrid);
  EXPECT_EQ(read->id, a.id);

  // A kind that does not fit the map is damage.
  StoredMap wrong = a;
  wrong.source = SourceKind::kRectWorld;
  EXPECT_EQ(MapStore::DecodeFile(MapStore::EncodeFile(wrong)).status().code(),
            absl::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace dpnav::server
