# dpnav-server: the gRPC planning service (prepared maps kept per map id). dpnav_server_lib holds
# everything but main(); the tests (tests/server) link it and run the server
# in-process.
find_package(OpenSSL REQUIRED)
# Debian's civetweb CMake package references a /usr/bin/civetweb that the
# -dev package does not install, so find the library directly.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
if(NOT TARGET dpnav_civetweb)
  add_library(dpnav_civetweb INTERFACE)
  target_include_directories(dpnav_civetweb SYSTEM INTERFACE ${CIVETWEB_INCLUDE_DIR})
  target_link_libraries(dpnav_civetweb INTERFACE ${CIVETWEB_LIBRARY} Threads::Threads
                        ${CMAKE_DL_LIBS})
endif()

add_library(dpnav_server_lib STATIC
  bearer_auth.cc
  byte_size.cc
  fleet_service.cc
  map_codec.cc
  map_registry.cc
  map_store.cc
  map_updates.cc
  map_watch.cc
  metrics.cc
  metrics_http.cc
  plan_clearance.cc
  plan_orders.cc
  render_orders.cc
  planner_service.cc
  planner_service_admin.cc
  render_handler.cc
  request_recorder.cc
  reflection_v1.cc
  request_validation.cc
  reservations.cc
  server.cc
  status_mapping.cc
  untrusted_text.cc
  waypoint_fields.cc
  worker_pool.cc)
target_include_directories(dpnav_server_lib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_options(dpnav_server_lib PRIVATE ${DPNAV_WARNINGS})
target_link_libraries(dpnav_server_lib
  PUBLIC dpnav_planning dpnav_fleet dpnav_map_io dpnav_render dpnav_grpc dpnav_proto gRPC::grpc++ gRPC::grpc++_reflection
         spdlog::spdlog absl::flags absl::flags_parse absl::flags_usage
         absl::flags_reflection absl::status absl::statusor absl::strings
         absl::synchronization absl::time absl::flat_hash_map
         dpnav_civetweb OpenSSL::Crypto Threads::Threads)
set_target_properties(dpnav_server_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(dpnav::server ALIAS dpnav_server_lib)

add_executable(dpnav-server main.cc)
target_compile_options(dpnav-server PRIVATE ${DPNAV_WARNINGS})
target_link_libraries(dpnav-server PRIVATE dpnav_server_lib)

include(GNUInstallDirs)
install(TARGETS dpnav-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The process-level tests start the real binary: build it with them. (tests/
# is configured after server/, so this runs once the whole tree is read.)
function(dpnav_server_test_dependencies)
  if(TARGET server_process_test)
    add_dependencies(server_process_test dpnav-server)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL dpnav_server_test_dependencies)
