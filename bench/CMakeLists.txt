# Google Benchmark targets: one executable per *_benchmark.cc.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${DPNAV_WARNINGS})
  target_compile_definitions(${name} PRIVATE DPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE dpnav_planning dpnav_map_io benchmark::benchmark)
endforeach()

# The tour benchmark's reference optimum (bench/README.md, waypoint tours).
find_package(nlohmann_json 3 REQUIRED)
add_executable(dpnav-tour-oracle tour_oracle.cc)
target_compile_options(dpnav-tour-oracle PRIVATE ${DPNAV_WARNINGS})
target_include_directories(dpnav-tour-oracle PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dpnav-tour-oracle PRIVATE dpnav_planning dpnav_map_io nlohmann_json::nlohmann_json)

# The clearance/length table (bench/README.md): dp_plus, skeleton and
# min_clearance paths on the ROS maps.
add_executable(dpnav-clearance-table clearance_table.cc)
target_compile_options(dpnav-clearance-table PRIVATE ${DPNAV_WARNINGS})
target_include_directories(dpnav-clearance-table PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dpnav-clearance-table PRIVATE dpnav_planning dpnav_map_io)
# dpnav-clearance-dial: the clearance/length dial swept over weights (bench/README.md).
add_executable(dpnav-clearance-dial clearance_dial_table.cc)
target_compile_options(dpnav-clearance-dial PRIVATE ${DPNAV_WARNINGS})
target_include_directories(dpnav-clearance-dial PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dpnav-clearance-dial PRIVATE dpnav_planning dpnav_map_io)
