# Install rules and the exported CMake package for dpnav::client, so that
# another project can:
#   find_package(dpnav REQUIRED)
#   target_link_libraries(app PRIVATE dpnav::client)
# Installed: the client headers, the generated dpnav.v1 / grpc.health.v1
# headers, libdpnav_client.a, libdpnav_grpc.a, libdpnav_proto.a, the .proto
# files (share/dpnav/proto, for other languages), dpnav-loadtest, and
# lib/cmake/dpnav/{dpnavConfig,dpnavConfigVersion,dpnavTargets}.cmake
# (component `client`; dpnav-loadtest is component `tools`).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(DPNAV_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dpnav)
set(DPNAV_GEN_DIR ${PROJECT_BINARY_DIR}/proto/gen)

# Exported as dpnav::proto, dpnav::grpc, dpnav::client (the same names as
# the aliases inside this build).
set_target_properties(dpnav_proto PROPERTIES EXPORT_NAME proto)
set_target_properties(dpnav_grpc PROPERTIES EXPORT_NAME grpc)

install(TARGETS dpnav_client dpnav_grpc dpnav_proto
  EXPORT dpnavTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT client
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT client
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/dpnav
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT client FILES_MATCHING PATTERN "*.h")
install(FILES
    ${DPNAV_GEN_DIR}/dpnav/v1/dpnav.pb.h
    ${DPNAV_GEN_DIR}/dpnav/v1/dpnav.grpc.pb.h
    ${DPNAV_GEN_DIR}/dpnav/v1/record.pb.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dpnav/v1 COMPONENT client)
install(FILES
    ${DPNAV_GEN_DIR}/grpc/health/v1/health.pb.h
    ${DPNAV_GEN_DIR}/grpc/health/v1/health.grpc.pb.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grpc/health/v1 COMPONENT client)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/proto/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/dpnav/proto COMPONENT client
  FILES_MATCHING PATTERN "*.proto")

install(EXPORT dpnavTargets NAMESPACE dpnav:: DESTINATION ${DPNAV_CMAKE_DIR} COMPONENT client)
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/dpnavConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dpnavConfig.cmake
  INSTALL_DESTINATION ${DPNAV_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dpnavConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES
    ${CMAKE_CURRENT_BINARY_DIR}/dpnavConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/dpnavConfigVersion.cmake
  DESTINATION ${DPNAV_CMAKE_DIR} COMPONENT client)

# `cmake --install BUILD --component client --prefix P` installs only the
# above; tests/CI build examples/consumer against it (scripts/consumer_test.sh).
if(DPNAV_BUILD_TESTS)
  # (The top level enables testing after add_subdirectory(client).)
  enable_testing()
  add_test(NAME consumer_find_package
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/consumer_test.sh
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)
endif()
