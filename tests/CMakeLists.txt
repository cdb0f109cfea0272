include(GoogleTest)

# Each *_test.cc is its own executable so one area can be built and run alone.
function(dpnav_add_tests dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc)
  foreach(src ${srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src} ${ARGN})
    target_compile_options(${name} PRIVATE ${DPNAV_WARNINGS})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${DPNAV_TEST_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      DPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      DPNAV_BINARY_DIR="${PROJECT_BINARY_DIR}")
    if(TARGET dpnav_tsan_shim)
      target_link_libraries(${name} PRIVATE dpnav_tsan_shim)
    endif()
    # Label "tsan": the concurrency tests scripts/test-sanitizers.sh runs under TSan.
    set(props TIMEOUT 600)
    if(name IN_LIST DPNAV_TSAN_TESTS)
      list(APPEND props LABELS tsan)
      add_dependencies(dpnav_tsan_tests ${name})
    endif()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES ${props})
  endforeach()
endfunction()

# The server's and core's concurrency tests: what CI runs under TSan
# (`cmake --build --preset tsan --target dpnav_tsan_tests`, `ctest -L tsan`).
set(DPNAV_TSAN_TESTS prepared_map_concurrency_test server_units_test server_rpc_test
    server_lifecycle_test)
add_custom_target(dpnav_tsan_tests)

# TSan builds: make Debian's uninstrumented absl::Mutex & co. visible to TSan
# (see tests/sanitizers/absl_tsan_shim.cc). An object library, so that its
# definitions always win over libabsl_synchronization.so's; -rdynamic exports
# them so the library's own calls reach them too.
if("thread" IN_LIST DPNAV_SANITIZE)
  add_library(dpnav_tsan_shim OBJECT sanitizers/absl_tsan_shim.cc)
  target_compile_options(dpnav_tsan_shim PRIVATE ${DPNAV_WARNINGS})
  target_link_libraries(dpnav_tsan_shim PUBLIC absl::synchronization ${CMAKE_DL_LIBS})
  target_link_options(dpnav_tsan_shim INTERFACE -rdynamic)
endif()

set(DPNAV_TEST_LIBS dpnav_core dpnav_testing)
add_library(dpnav_testing STATIC testing/test_support.cc testing/brute_force.cc)
target_include_directories(dpnav_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(dpnav_testing PRIVATE ${DPNAV_WARNINGS})
target_compile_definitions(dpnav_testing PRIVATE DPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(dpnav_testing PUBLIC dpnav_core GTest::gtest)
dpnav_add_tests(core)
# End-to-end tests of the dpnav binary (they run it, so it must be built first).
dpnav_add_tests(cli)
add_dependencies(cli_test dpnav)
# render_test parses the SVG it renders with expat (Debian: libexpat1-dev).
if(TARGET render_test)
  find_package(EXPAT REQUIRED)
  target_link_libraries(render_test PRIVATE EXPAT::EXPAT)
endif()
# `dpnav render` end to end (runs the binary, parses its SVG with expat).
if(TARGET render_command_test)
  find_package(EXPAT REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_dependencies(render_command_test dpnav)
  target_link_libraries(render_command_test PRIVATE EXPAT::EXPAT nlohmann_json::nlohmann_json)
endif()

# Server and client tests: their owners set the libraries these link (see
# server/CMakeLists.txt and client/CMakeLists.txt, which define the targets).
if(DPNAV_BUILD_SERVER AND TARGET dpnav_server_lib)
  set(DPNAV_TEST_LIBS dpnav_core dpnav_testing dpnav_server_lib)
  dpnav_add_tests(server)
endif()
if(DPNAV_BUILD_SERVER AND TARGET dpnav_client)
  set(DPNAV_TEST_LIBS dpnav_core dpnav_testing dpnav_client)
  if(TARGET dpnav_server_lib)
    list(APPEND DPNAV_TEST_LIBS dpnav_server_lib)
  endif()
  dpnav_add_tests(client)
endif()

# RenderPath over gRPC and `dpnav --server ADDR render`: they parse the SVG
# with expat (tests/testing/svg_check.h); the CLI test runs the dpnav binary.
foreach(t server_render_test cli_render_test)
  if(TARGET ${t})
    find_package(EXPAT REQUIRED)
    target_link_libraries(${t} PRIVATE EXPAT::EXPAT)
  endif()
endforeach()
if(TARGET cli_render_test)
  add_dependencies(cli_render_test dpnav)
endif()
