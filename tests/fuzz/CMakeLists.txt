# Fuzz targets (bad input never crashes or hangs): one <name>_fuzzer.cc per target, each defining
# LLVMFuzzerTestOneInput; seed corpora in corpus/<name>/.
# - DPNAV_BUILD_FUZZERS=ON (preset `fuzz`, clang): linked with libFuzzer,
#   ASan and UBSan (the top CMakeLists instruments all project code).
# - Otherwise: linked with replay_main.cc, so the ordinary build replays the
#   corpora as ctests (fuzz_replay_<name>).
# The target `dpnav_fuzzers` builds them all.
add_custom_target(dpnav_fuzzers)

function(dpnav_add_fuzzer name)
  set(target ${name}_fuzzer)
  if(DPNAV_BUILD_FUZZERS)
    add_executable(${target} ${name}_fuzzer.cc)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${name}_fuzzer.cc replay_main.cc)
  endif()
  target_compile_options(${target} PRIVATE ${DPNAV_WARNINGS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARGN})
  add_dependencies(dpnav_fuzzers ${target})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(DPNAV_BUILD_FUZZERS)
    # -runs=0: execute the corpus once, no fuzzing.
    add_test(NAME fuzz_replay_${name} COMMAND ${target} -runs=0 ${corpus})
  else()
    add_test(NAME fuzz_replay_${name} COMMAND ${target} ${corpus})
  endif()
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 60 LABELS fuzz)
endfunction()

dpnav_add_fuzzer(movingai dpnav_map_io)
dpnav_add_fuzzer(ros_map dpnav_map_io)
dpnav_add_fuzzer(rect_world_json dpnav_map_io)
dpnav_add_fuzzer(thinning dpnav_planning)
if(DPNAV_BUILD_SERVER AND TARGET dpnav_server_lib)
  dpnav_add_fuzzer(plan_path_request dpnav_server_lib)
endif()
