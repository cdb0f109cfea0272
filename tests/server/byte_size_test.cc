// Unit tests of server/byte_size: the byte sizes the server's flags take.
#include "server/byte_size.h"

#include <cstdint>

#include "gtest/gtest.h"

namespace dpnav::server {
namespace {

TEST(ByteSize, ParsesSuffixes) {
  uint64_t b = 0;
  ASSERT_TRUE(ParseByteSize("1048576", &b));
  EXPECT_EQ(b, 1048576u);
  ASSERT_TRUE(ParseByteSize("512Mi", &b));
  EXPECT_EQ(b, 512u << 20);
  ASSERT_TRUE(ParseByteSize("2G", &b));
  EXPECT_EQ(b, 2000000000u);
  EXPECT_FALSE(ParseByteSize("lots", &b));
  EXPECT_FALSE(ParseByteSize("-5", &b));
}

}  // namespace
}  // namespace dpnav::server
