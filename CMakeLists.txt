cmake_minimum_required(VERSION 3.25)
project(dpnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(DPNAV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DPNAV_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(DPNAV_BUILD_SERVER "Build the gRPC server, client and tools" ON)
option(DPNAV_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang; preset fuzz)" OFF)
if(DPNAV_BUILD_FUZZERS)
  # Coverage for libFuzzer and ASan + UBSan on all project code the fuzzers
  # reach; a UBSan finding aborts (it is a crash to the fuzzer).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are errors for the project's own code only (generated code is exempt).
set(DPNAV_WARNINGS -Wall -Wextra -Werror)

# Sanitizers for every target in the tree (see tests/sanitizers/README.md and the
# asan-ubsan / tsan presets): a list of address, undefined, thread.
set(DPNAV_SANITIZE "" CACHE STRING "Sanitizers to build with: a list of address, undefined, thread")
if(DPNAV_SANITIZE)
  foreach(san ${DPNAV_SANITIZE})
    if(NOT san MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "DPNAV_SANITIZE: unknown sanitizer '${san}'")
    endif()
  endforeach()
  if("thread" IN_LIST DPNAV_SANITIZE AND "address" IN_LIST DPNAV_SANITIZE)
    message(FATAL_ERROR "DPNAV_SANITIZE: thread and address cannot be combined")
  endif()
  list(JOIN DPNAV_SANITIZE "," dpnav_san_list)
  set(dpnav_san_flags -fsanitize=${dpnav_san_list} -fno-omit-frame-pointer)
  if("undefined" IN_LIST DPNAV_SANITIZE)
    # A UBSan finding must fail the test, not just print.
    list(APPEND dpnav_san_flags -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${dpnav_san_flags})
  add_link_options(${dpnav_san_flags})
endif()

find_package(Threads REQUIRED)
find_package(absl REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Protobuf REQUIRED)
if(DPNAV_BUILD_SERVER)
  find_package(gRPC REQUIRED)
endif()

add_subdirectory(proto)
add_subdirectory(core)
if(DPNAV_BUILD_SERVER)
  add_subdirectory(server)
endif()
add_subdirectory(client)

if(DPNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  add_subdirectory(tests/fuzz)  # Corpus replay (or the fuzzers themselves).
endif()
if(DPNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
