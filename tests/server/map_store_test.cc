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
// source-kind flag was cleared (its payload no longer parses). The version
// flag (bit 1) is known, so setting it on a plain map's file makes the payload
// fail to parse instead.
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
    if (bit == 1) continue;
    EXPECT_THAT(std::string(s.message()), ::testing::HasSubstr("flags")) << bit;
  }
  std::string cleared = bytes;
  cleared[12] = 0;
  EXPECT_EQ(MapStore::DecodeFile(cleared).status().code(), absl::StatusCode::kDataLoss);
}

// A live map's version (parent, base, number, expiry, changes) survives the
// store, and every byte of its file is covered (flipping any one is refused).
TEST(MapStore, KeepsALiveMapsVersion) {
  StoredMap a = Stored(RectWorldMap());
  a.version.parent_id = "m_0123456789abcdef0123456789abcdef";
  a.version.base_id = "m_fedcba9876543210fedcba9876543210";
  a.version.number = 3;
  a.version.expires_unix_ms = 1234567890123;
  a.version.changes.block = {Box{Vec2(1, 2), Vec2(3, 4)}};
  a.version.changes.clear = {Box{Vec2(5, 6), Vec2(7, 8)}, Box{Vec2(0, 0), Vec2(1, 1)}};
  const std::string bytes = MapStore::EncodeFile(a);
  auto back = MapStore::DecodeFile(bytes);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->version.parent_id, a.version.parent_id);
  EXPECT_EQ(back->version.base_id, a.version.base_id);
  EXPECT_EQ(back->version.number, 3u);
  EXPECT_EQ(back->version.expires_unix_ms, 1234567890123);
  ASSERT_EQ(back->version.changes.block.size(), 1u);
  EXPECT_EQ(back->version.changes.block[0].max, Vec2(3, 4));
  ASSERT_EQ(back->version.changes.clear.size(), 2u);
  EXPECT_EQ(back->version.changes.clear[0].min, Vec2(5, 6));
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] ^= 0x10;
    EXPECT_FALSE(MapStore::DecodeFile(bad).ok()) << "byte " << i;
  }
  // A plain map reads back as version 0.
  auto plain = MapStore::DecodeFile(MapStore::EncodeFile(Stored(GridMap())));
  ASSERT_TRUE(plain.ok());
  EXPECT_FALSE(plain->version.is_version());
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
