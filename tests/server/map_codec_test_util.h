// A helper for the server's unit tests that need a decoded map: the
// registration decoder (server/map_codec) run on a v1::Map, failing the test
// when the map does not decode.
#ifndef DPNAV_TESTS_SERVER_MAP_CODEC_TEST_UTIL_H_
#define DPNAV_TESTS_SERVER_MAP_CODEC_TEST_UTIL_H_

#include "dpnav/v1/dpnav.pb.h"
#include "gtest/gtest.h"
#include "server/map_codec.h"

namespace dpnav::server::testing {

// `map` decoded as RegisterMap would with the given preparation options and
// default limits; an empty CanonicalMap (and a failed expectation) otherwise.
inline CanonicalMap MustDecode(const v1::Map& map, double radius = 0, double raster = 0) {
  v1::PrepareOptions o;
  o.set_robot_radius(radius);
  o.set_raster_resolution(raster);
  auto decoded = DecodeRegistration(map, o, MapLimits{});
  EXPECT_TRUE(decoded.ok()) << decoded.status();
  return decoded.ok() ? *decoded : CanonicalMap{};
}

}  // namespace dpnav::server::testing

#endif  // DPNAV_TESTS_SERVER_MAP_CODEC_TEST_UTIL_H_
