#!/usr/bin/env bash
# Builds dpnav under the sanitizers and runs the tests CI runs there:
#   ASan + UBSan (preset asan-ubsan, build-asan/): every unit and integration test;
#   TSan (preset tsan, build-tsan/): the server's and core's concurrency tests
#   (ctest label "tsan", built by the dpnav_tsan_tests target).
# Usage: bash scripts/test-sanitizers.sh [asan|tsan|all]   (default all; after
# scripts/install-deps.sh). JOBS defaults to 2. See tests/sanitizers/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/compiler-cache.sh
ROOT=$PWD
WHAT=${1:-all}
JOBS=${JOBS:-2}

# Any finding fails its test: ASan aborts (leaks included), UBSan halts on the
# first report (the code is also built with -fno-sanitize-recover=undefined),
# TSan exits non-zero on the first report not suppressed.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS=suppressions=$ROOT/tests/sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1

# Tests that cannot run meaningfully under ASan, with the reason (ctest -E):
#  consumer_find_package: installs the (instrumented) static libraries and builds
#    examples/consumer against them without -fsanitize, which cannot link; it
#    checks packaging, not memory safety, and runs in the ordinary build.
ASAN_EXCLUDE='^consumer_find_package$'

section() { printf '\n=== %s (%s) ===\n' "$1" "$(date -u +%H:%M:%S)"; }

if [[ $WHAT == all || $WHAT == asan ]]; then
  section "ASan + UBSan: configure and build"
  cmake --preset asan-ubsan
  cmake --build --preset asan-ubsan -j "$JOBS"
  section "ASan + UBSan: all unit and integration tests"
  echo "skipped under ASan: $ASAN_EXCLUDE (see the comment in $0)"
  ctest --preset asan-ubsan -j "$JOBS" --timeout 900 -E "$ASAN_EXCLUDE"
fi

if [[ $WHAT == all || $WHAT == tsan ]]; then
  section "TSan: configure and build the concurrency tests"
  cmake --preset tsan
  cmake --build --preset tsan -j "$JOBS" --target dpnav_tsan_tests
  section "TSan: concurrency tests (label tsan)"
  ctest --preset tsan -j "$JOBS" --timeout 900 -L '^tsan$'
fi
section "sanitizer runs passed"
