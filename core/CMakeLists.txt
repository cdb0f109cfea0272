# dpnav::core: the planning library. No gRPC; protobuf only privately (the
# rectangle-world JSON reader parses the proto3 JSON form of dpnav.v1.RectWorld).
file(GLOB CORE_SRCS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc)
list(FILTER CORE_SRCS EXCLUDE REGEX "(_test|_benchmark)\\.cc$")

add_library(dpnav_core STATIC ${CORE_SRCS})
target_include_directories(dpnav_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_compile_options(dpnav_core PRIVATE ${DPNAV_WARNINGS})
target_link_libraries(dpnav_core
  PUBLIC Eigen3::Eigen absl::status absl::statusor absl::strings absl::time
         absl::synchronization absl::span absl::str_format absl::flat_hash_map
         absl::inlined_vector absl::random_random
  PRIVATE dpnav_proto yaml-cpp spdlog::spdlog Threads::Threads)
set_target_properties(dpnav_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(dpnav::core ALIAS dpnav_core)

# The command-line tool (batch planning on files; server commands are added by
# client/ when the server is built).
