// Helpers shared by the tests: locating the repository, the build and ../shared.
// Thread-safe: every function only reads constants and the file system.
#ifndef DPNAV_TESTS_TESTING_TEST_SUPPORT_H_
#define DPNAV_TESTS_TESTING_TEST_SUPPORT_H_

#include <optional>
#include <string>

namespace dpnav::testing {

// `rel` under the repository's root and under the build directory. The two
// roots are compiled into test_support.cc alone, so that every other test
// file compiles the same in every clone (and a compiler cache can share it).
std::string SourcePath(const std::string& rel);
std::string BinaryPath(const std::string& rel);

// The absolute path of the `shared/` folder beside the repository (or
// $DPNAV_SHARED_DIR), or nullopt when it is absent.
std::optional<std::string> SharedDir();

// Use at the top of a test that needs ../shared:
//   DPNAV_REQUIRE_SHARED(dir);  // skips with a message when absent.
#define DPNAV_REQUIRE_SHARED(var)                                  \
  auto var##_opt = ::dpnav::testing::SharedDir();                  \
  if (!var##_opt)                                                  \
    GTEST_SKIP() << "../shared is absent (it is not part of the "  \
                    "repository); skipping this data-driven test"; \
  const std::string var = *var##_opt

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_TEST_SUPPORT_H_
