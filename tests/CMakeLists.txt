include(GoogleTest)

# Each *_test.cc is its own executable so one area can be built and run alone.
function(dpnav_add_tests dir)
  cmake_parse_arguments(arg "" "" "EXCLUDE" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cc)
  foreach(src ${srcs})
    get_filename_component(name ${src} NAME_WE)
    if(name IN_LIST arg_EXCLUDE)
      continue()
    endif()
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${DPNAV_WARNINGS})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${DPNAV_TEST_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
    if(TARGET dpnav_tsan_shim)
      target_link_libraries(${name} PRIVATE dpnav_tsan_shim)
    endif()
    # Label "tsan": the concurrency tests scripts/test-sanitizers.sh runs under TSan.
    set(props TIMEOUT 600)
    if(name IN_LIST DPNAV_TSAN_TESTS)
      list(APPEND props LABELS tsan)
      add_dependencies(dpnav_tsan_tests ${name})
    endif()
    # Table rows (TEST_P) are named by tests/testing/param_name.h, so their
    # ctest names are "Rows/Suite.Test/row_name" without the printed value.
    gtest_discover_tests(${name} NO_PRETTY_VALUES DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
      WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES ${props})
  endforeach()
endfunction()

# The server's and core's concurrency tests: what CI runs under TSan
# (`cmake --build --preset tsan --target dpnav_tsan_tests`, `ctest -L tsan`).
set(DPNAV_TSAN_TESTS prepared_map_concurrency_test worker_pool_test server_rpc_test
    server_lifecycle_test server_live_maps_test)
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

set(DPNAV_CORE_LIBS dpnav_planning dpnav_map_io dpnav_render)
add_library(dpnav_testing STATIC testing/test_support.cc testing/brute_force.cc
            testing/fleet_checker.cc)
target_include_directories(dpnav_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(dpnav_testing PRIVATE ${DPNAV_WARNINGS})
# The clone's and the build's paths reach this one file only (SourcePath and
# BinaryPath): the tests themselves compile the same in every clone, so the
# compiler cache serves them to a fresh clone in another folder.
set_source_files_properties(testing/test_support.cc PROPERTIES COMPILE_DEFINITIONS
  "DPNAV_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";DPNAV_BINARY_DIR=\"${PROJECT_BINARY_DIR}\"")
target_link_libraries(dpnav_testing PUBLIC dpnav_planning dpnav_fleet dpnav_map_io GTest::gtest)

# Tests mirror the libraries: tests/core/<folder>/ tests core/<folder>/ (and
# only these may include that folder's internal/ headers).
set(DPNAV_TEST_LIBS dpnav_planning dpnav_map_io dpnav_testing)
dpnav_add_tests(core/planning)
dpnav_add_tests(core/io)
set(DPNAV_TEST_LIBS dpnav_fleet dpnav_planning dpnav_map_io dpnav_testing)
dpnav_add_tests(core/fleet)
set(DPNAV_TEST_LIBS dpnav_render dpnav_planning dpnav_map_io dpnav_testing)
dpnav_add_tests(core/render)
find_package(EXPAT REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# render_test parses the SVG it renders with expat (Debian: libexpat1-dev).
target_link_libraries(render_test PRIVATE EXPAT::EXPAT)
target_link_libraries(render_orders_test PRIVATE EXPAT::EXPAT)
# fleet_svg_test parses the animated fleet picture the same way.
target_link_libraries(fleet_svg_test PRIVATE EXPAT::EXPAT)

# Server and client tests: their owners set the libraries these link (see
# server/CMakeLists.txt and client/CMakeLists.txt, which define the targets).
if(DPNAV_BUILD_SERVER AND TARGET dpnav_server_lib)
  set(DPNAV_TEST_LIBS ${DPNAV_CORE_LIBS} dpnav_testing dpnav_server_lib)
  dpnav_add_tests(server)
endif()
if(DPNAV_BUILD_SERVER AND TARGET dpnav_client)
  set(DPNAV_TEST_LIBS ${DPNAV_CORE_LIBS} dpnav_testing dpnav_client)
  if(TARGET dpnav_server_lib)
    list(APPEND DPNAV_TEST_LIBS dpnav_server_lib)
  endif()
  dpnav_add_tests(client)
  # The Python order example's test parses the picture it writes.
  if(TARGET python_example_test)
    target_link_libraries(python_example_test PRIVATE EXPAT::EXPAT)
  endif()
endif()

# The dpnav CLI's tests, all in tests/cli: they run the dpnav binary (so it is
# built first); the cli_server/cli_render/cli_bad_input ones also start a real
# server on loopback, so they need the server and client libraries.
set(DPNAV_TEST_LIBS ${DPNAV_CORE_LIBS} dpnav_testing nlohmann_json::nlohmann_json EXPAT::EXPAT)
set(DPNAV_CLI_SERVER_TESTS cli_bad_input_test cli_render_test cli_server_test
    cli_live_maps_test)
list(APPEND DPNAV_CLI_SERVER_TESTS cli_drive_flags_test)
list(APPEND DPNAV_CLI_SERVER_TESTS cli_render_orders_test)
if(DPNAV_BUILD_SERVER AND TARGET dpnav_client AND TARGET dpnav_server_lib)
  list(APPEND DPNAV_TEST_LIBS dpnav_client dpnav_server_lib)
  dpnav_add_tests(cli)
else()
  dpnav_add_tests(cli EXCLUDE ${DPNAV_CLI_SERVER_TESTS})
endif()
foreach(t cli_test cli_plan_fleet_test render_command_test ${DPNAV_CLI_SERVER_TESTS})
  if(TARGET ${t})
    add_dependencies(${t} dpnav)
  endif()
endforeach()

# RenderPath over gRPC parses the SVG with expat (tests/testing/svg_check.h).
if(TARGET server_render_test)
  target_link_libraries(server_render_test PRIVATE EXPAT::EXPAT)
endif()
if(TARGET server_render_orders_test)
  target_link_libraries(server_render_orders_test PRIVATE EXPAT::EXPAT)
endif()
if(TARGET server_render_clearance_test)
  target_link_libraries(server_render_clearance_test PRIVATE EXPAT::EXPAT)
endif()

# The layout's walls (docs/ARCHITECTURE.md): private internal/ headers and the
# direction of dependencies, checked on the sources.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME source_include_walls
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_includes.py ${PROJECT_SOURCE_DIR})
set_tests_properties(source_include_walls PROPERTIES TIMEOUT 60 LABELS source)
# No source file over 600 lines and no function over 80 (scripts/long_functions.py).
add_test(NAME source_sizes
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/long_functions.py --check
          ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/server ${PROJECT_SOURCE_DIR}/client)
set_tests_properties(source_sizes PROPERTIES TIMEOUT 60 LABELS source)
# Every C++ file as clang-format-14 makes it (scripts/check-format.sh).
find_program(DPNAV_CLANG_FORMAT clang-format-14)
if(DPNAV_CLANG_FORMAT)
  add_test(NAME source_format
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh ${PROJECT_SOURCE_DIR})
  set_tests_properties(source_format PROPERTIES TIMEOUT 120 LABELS source
                       ENVIRONMENT CLANG_FORMAT=${DPNAV_CLANG_FORMAT})
endif()
