# Python stubs for dpnav.v1, generated at build time into
# ${CMAKE_CURRENT_BINARY_DIR}/gen (never committed), for fleet_manager.py,
# order_client.py and tests/client/python_example_test.cc.
#
# Debian's python3-grpc-tools (1.14) bundles a protoc too old for proto3
# `optional` fields, so the messages come from Debian's protoc (3.21, the
# same one the C++ build uses) and the service stubs from Debian's
# grpc_python_plugin (protobuf-compiler-grpc); python3-grpcio and
# python3-protobuf run them.
set(DPNAV_PYTHON_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
find_program(DPNAV_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DPNAV_PYTHON3)
  find_program(DPNAV_PYTHON3 NAMES python3)
endif()
find_program(DPNAV_GRPC_PYTHON_PLUGIN grpc_python_plugin)
set(DPNAV_PYTHON_OK FALSE)
if(DPNAV_PYTHON3 AND DPNAV_GRPC_PYTHON_PLUGIN)
  execute_process(COMMAND ${DPNAV_PYTHON3} -c "import grpc, google.protobuf"
    RESULT_VARIABLE dpnav_python_grpc_missing OUTPUT_QUIET ERROR_QUIET)
  if(dpnav_python_grpc_missing EQUAL 0)
    set(DPNAV_PYTHON_OK TRUE)
  endif()
endif()
if(NOT DPNAV_PYTHON_OK)
  message(STATUS "dpnav: no python3 with grpcio + grpc_python_plugin; Python stubs skipped")
  file(REMOVE ${CMAKE_CURRENT_BINARY_DIR}/python3_path.txt)
  return()
endif()

set(stubs
  ${DPNAV_PYTHON_GEN}/dpnav/v1/dpnav_pb2.py
  ${DPNAV_PYTHON_GEN}/dpnav/v1/dpnav_pb2_grpc.py
  ${DPNAV_PYTHON_GEN}/dpnav/v1/record_pb2.py)
add_custom_command(
  OUTPUT ${stubs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DPNAV_PYTHON_GEN}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto
          --python_out=${DPNAV_PYTHON_GEN} --grpc_python_out=${DPNAV_PYTHON_GEN}
          --plugin=protoc-gen-grpc_python=${DPNAV_GRPC_PYTHON_PLUGIN}
          ${PROJECT_SOURCE_DIR}/proto/dpnav/v1/dpnav.proto
          ${PROJECT_SOURCE_DIR}/proto/dpnav/v1/record.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/proto/dpnav/v1/dpnav.proto
          ${PROJECT_SOURCE_DIR}/proto/dpnav/v1/record.proto
  COMMENT "Python stubs for dpnav.v1")
add_custom_target(dpnav_python_stubs ALL DEPENDS ${stubs})
# Where the test finds the interpreter that has grpcio.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/python3_path.txt "${DPNAV_PYTHON3}\n")
