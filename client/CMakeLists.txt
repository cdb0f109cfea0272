# client/: dpnav::client (the C++ client library), the dpnav CLI's server
# commands, dpnav-loadtest, the Python example, and the install/export rules
# that let other projects find_package(dpnav).
if(DPNAV_BUILD_SERVER)
  add_library(dpnav_client STATIC
    src/client.cc
    src/client_impl.cc
    src/client_names.cc
    src/client_options.cc
    src/client_plan_calls.cc
    src/fleet_calls.cc
    src/map_file.cc
    src/orders.cc
    src/live_maps.cc)
  target_include_directories(dpnav_client PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_compile_options(dpnav_client PRIVATE ${DPNAV_WARNINGS})
  target_link_libraries(dpnav_client
    PUBLIC dpnav_grpc dpnav_proto absl::status absl::statusor absl::time
    PRIVATE absl::strings absl::str_format absl::synchronization absl::flat_hash_map
            yaml-cpp Threads::Threads)
  set_target_properties(dpnav_client PROPERTIES
    POSITION_INDEPENDENT_CODE ON EXPORT_NAME client)
  add_library(dpnav::client ALIAS dpnav_client)
endif()

# The dpnav CLI (owned by the CLI work); its server commands (`dpnav --server
# ADDR register|maps|plan|health`) live in cli_server/ and are added here.
add_subdirectory(cli)
if(DPNAV_BUILD_SERVER AND TARGET dpnav)
  target_sources(dpnav PRIVATE cli_server/server_commands.cc cli_server/connection_flags.cc
                               cli_server/render_remote.cc cli_server/plan_order_flags.cc
                               cli_server/live_map_commands.cc
                               cli_server/plan_fleet_remote.cc)
  target_compile_definitions(dpnav PRIVATE DPNAV_CLI_WITH_SERVER=1)
  target_link_libraries(dpnav PRIVATE dpnav_client)
endif()

if(DPNAV_BUILD_SERVER)
  add_subdirectory(loadtest)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/install.cmake)
  add_subdirectory(python)
endif()
