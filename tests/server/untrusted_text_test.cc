// Tests of the escaping of request bytes (server/untrusted_text.h).
#include "server/untrusted_text.h"

#include <cmath>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

TEST(UntrustedText, EscapesEverythingButPrintableAscii) {
  EXPECT_EQ(EscapeUntrusted("plain text (1, 2) ok"), "plain text (1, 2) ok");
  EXPECT_EQ(EscapeUntrusted("a\nb\r\tc\\d"), "a\\nb\\r\\tc\\\\d");
  EXPECT_EQ(EscapeUntrusted(std::string("\xc3\x28\x00\x7f\x1b", 5)), "\\xc3(\\x00\\x7f\\x1b");
  EXPECT_EQ(EscapeUntrusted("abcdef", 3), "abc...(3 more bytes)");
  // Every byte value comes out as printable ASCII.
  std::string all;
  for (int c = 0; c < 256; ++c) all.push_back(static_cast<char>(c));
  for (char c : EscapeUntrusted(all)) {
    EXPECT_GE(c, 0x20);
    EXPECT_LE(c, 0x7e);
  }
}
}  // namespace
}  // namespace dpnav::server
