# dpnav: the command-line tool. Every .cc file in this folder is part of it
# (one file per command; see commands.h). client/CMakeLists.txt adds the
# server commands to this target when the server is built.
find_package(nlohmann_json 3 REQUIRED)

file(GLOB DPNAV_CLI_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(dpnav ${DPNAV_CLI_SRCS})
target_compile_options(dpnav PRIVATE ${DPNAV_WARNINGS})
target_include_directories(dpnav PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dpnav PRIVATE dpnav_planning dpnav_fleet dpnav_map_io dpnav_render nlohmann_json::nlohmann_json absl::strings
                                    absl::str_format absl::time)

include(GNUInstallDirs)
install(TARGETS dpnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
