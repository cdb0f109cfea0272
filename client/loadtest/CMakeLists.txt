# dpnav-loadtest: synthetic replays (needs core/planning and core/io to sample free points) and
# replaying them against a server through dpnav::client.
find_package(nlohmann_json 3 REQUIRED)
add_executable(dpnav-loadtest
  main.cc
  replay.cc
  runner.cc
  updates.cc
  synth.cc
  ${PROJECT_SOURCE_DIR}/client/cli_server/connection_flags.cc
  # The CLI's flag parser and output helpers (owned by the CLI work).
  ${PROJECT_SOURCE_DIR}/client/cli/args.cc
  ${PROJECT_SOURCE_DIR}/client/cli/cli_util.cc)
target_compile_options(dpnav-loadtest PRIVATE ${DPNAV_WARNINGS})
target_include_directories(dpnav-loadtest PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dpnav-loadtest PRIVATE dpnav_client dpnav_planning dpnav_map_io nlohmann_json::nlohmann_json
  absl::strings absl::str_format absl::synchronization absl::time Threads::Threads)
install(TARGETS dpnav-loadtest RUNTIME DESTINATION bin COMPONENT tools)
