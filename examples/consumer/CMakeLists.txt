# An example project that uses an installed dpnav through CMake:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/path/to/dpnav/prefix
#   cmake --build build-consumer && build-consumer/list_maps 127.0.0.1:50051
cmake_minimum_required(VERSION 3.16)
project(dpnav_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(dpnav 0.1 REQUIRED)

add_executable(list_maps main.cc)
target_link_libraries(list_maps PRIVATE dpnav::client)
