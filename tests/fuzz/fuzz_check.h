// FUZZ_CHECK for the fuzz targets: an invariant that does not hold prints
// what failed and aborts, which libFuzzer reports as a crash and the replay
// ctest as a failure. Header only; no state.
#ifndef DPNAV_TESTS_FUZZ_FUZZ_CHECK_H_
#define DPNAV_TESTS_FUZZ_FUZZ_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                                 \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

#endif  // DPNAV_TESTS_FUZZ_FUZZ_CHECK_H_
