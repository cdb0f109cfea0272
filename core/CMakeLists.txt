# core/: dpnav's libraries, one folder and one target each, dependencies
# pointing down only (render -> planning, io -> planning):
#   planning/  dpnav::planning  maps, collision, raster, thinning, skeleton
#                               graph, DP refinement, visibility graph,
#                               PreparedMap, Plan(). No protobuf, no YAML, no
#                               subprocess: what a robot embeds.
#   io/        dpnav::map_io    map and scenario files (rect-world JSON through
#                               protobuf, ROS YAML + PGM, MovingAI).
#   render/    dpnav::render    SVG pictures of maps and plans; PNG through
#                               the rsvg-convert program.
# Each folder's internal/ holds private code (namespace dpnav::<folder>_internal);
# scripts/check_includes.py (a ctest and a CI step) fails when anything outside the
# folder (or its mirrored tests/core/<folder>/) includes it.
function(dpnav_core_library target alias dir)
  file(GLOB srcs CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/internal/*.cc)
  list(FILTER srcs EXCLUDE REGEX "(_test|_benchmark)\\.cc$")
  add_library(${target} STATIC ${srcs})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:include>)
  target_compile_options(${target} PRIVATE ${DPNAV_WARNINGS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(${alias} ALIAS ${target})
endfunction()

dpnav_core_library(dpnav_planning dpnav::planning planning)
target_link_libraries(dpnav_planning
  PUBLIC Eigen3::Eigen absl::status absl::statusor absl::strings absl::time
         absl::synchronization absl::span absl::str_format absl::flat_hash_map
         absl::inlined_vector absl::random_random
  PRIVATE spdlog::spdlog Threads::Threads)

dpnav_core_library(dpnav_map_io dpnav::map_io io)
target_link_libraries(dpnav_map_io
  PUBLIC dpnav_planning absl::status absl::statusor absl::strings
  PRIVATE dpnav_proto yaml-cpp)

dpnav_core_library(dpnav_render dpnav::render render)
target_link_libraries(dpnav_render
  PUBLIC dpnav_planning absl::status absl::statusor absl::strings absl::time
  PRIVATE Threads::Threads)

# fleet/  dpnav::fleet  conflict-free timed paths for many robots (prioritized
#                       planning with continuous-time SIPP); planning only.
dpnav_core_library(dpnav_fleet dpnav::fleet fleet)
target_link_libraries(dpnav_fleet
  PUBLIC dpnav_planning absl::status absl::statusor absl::strings absl::time absl::span
         absl::flat_hash_map)
