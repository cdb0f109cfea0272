# Generated protobuf and gRPC code for dpnav.v1.
set(DPNAV_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/dpnav/v1/dpnav.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/dpnav/v1/record.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/health.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/grpc/reflection/v1/reflection.proto)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR})

set(PROTO_SRCS)
set(GRPC_SRCS)
foreach(proto ${DPNAV_PROTOS})
  get_filename_component(stem ${proto} NAME_WE)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  get_filename_component(rel_dir ${rel} DIRECTORY)
  set(pb_cc ${GEN_DIR}/${rel_dir}/${stem}.pb.cc)
  set(pb_h ${GEN_DIR}/${rel_dir}/${stem}.pb.h)
  add_custom_command(
    OUTPUT ${pb_cc} ${pb_h}
    COMMAND protobuf::protoc
    ARGS --cpp_out=${GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR} ${proto}
    DEPENDS ${proto}
    COMMENT "protoc ${stem}.proto")
  list(APPEND PROTO_SRCS ${pb_cc})
endforeach()

add_library(dpnav_proto STATIC ${PROTO_SRCS})
target_include_directories(dpnav_proto PUBLIC $<BUILD_INTERFACE:${GEN_DIR}>)
target_link_libraries(dpnav_proto PUBLIC protobuf::libprotobuf)
set_target_properties(dpnav_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(dpnav::proto ALIAS dpnav_proto)

if(DPNAV_BUILD_SERVER)
  # gRPC stubs: dpnav.v1.PathPlanner and the standard grpc.health.v1.Health
  # (the server answers health with gRPC's default service; the stubs are for
  # clients and tests), and grpc.reflection.v1 (served by server/
  # reflection_v1.cc beside gRPC's own v1alpha).
  set(GRPC_SRCS)
  foreach(rel dpnav/v1/dpnav grpc/health/v1/health grpc/reflection/v1/reflection)
    set(grpc_cc ${GEN_DIR}/${rel}.grpc.pb.cc)
    set(grpc_h ${GEN_DIR}/${rel}.grpc.pb.h)
    add_custom_command(
      OUTPUT ${grpc_cc} ${grpc_h}
      COMMAND protobuf::protoc
      ARGS --grpc_out=${GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}
           --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
           ${CMAKE_CURRENT_SOURCE_DIR}/${rel}.proto
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${rel}.proto
      COMMENT "grpc_cpp_plugin ${rel}.proto")
    list(APPEND GRPC_SRCS ${grpc_cc})
  endforeach()
  add_library(dpnav_grpc STATIC ${GRPC_SRCS})
  target_link_libraries(dpnav_grpc PUBLIC dpnav_proto gRPC::grpc++)
  set_target_properties(dpnav_grpc PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(dpnav::grpc ALIAS dpnav_grpc)
endif()
