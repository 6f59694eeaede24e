# A C++ program that uses the EC-MAPS core through its exported CMake target,
# as a C++ user would: find_package(ecmaps) + ecmaps::core, no Python.
# make test-native configures it against build-core/ and runs it.
cmake_minimum_required(VERSION 3.18)
project(ecmaps_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ecmaps REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ecmaps::core)
