# Google Benchmark targets: one executable per *_benchmark.cc.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${DPNAV_WARNINGS})
  target_compile_definitions(${name} PRIVATE DPNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE dpnav_planning dpnav_map_io benchmark::benchmark)
endforeach()
