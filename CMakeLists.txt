# EC-MAPS: builds the native core (the static library ecmaps_core, exported as
# the CMake target ecmaps::core) and, with ECMAPS_PYTHON (on by default), the
# Python module ecmaps._core, the package folder build/ecmaps/ (importable with
# PYTHONPATH=build) and the add-on zip build/ecmaps-<version>.zip.
# cmake -DECMAPS_PYTHON=OFF builds the core and its GoogleTest suite with no
# Python or pybind11 at all.
cmake_minimum_required(VERSION 3.18)
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/VERSION" ECMAPS_VERSION LIMIT_COUNT 1)
project(ecmaps VERSION ${ECMAPS_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(ECMAPS_TESTS "Build the GoogleTest suite" ON)
option(ECMAPS_BENCH "Build the Google Benchmark programs" ON)
option(ECMAPS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ECMAPS_PYTHON "Build the Python module, the package and the add-on zip" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# OpenSubdiv (Debian libosd-dev) ships no CMake config: find its CPU library.
find_path(OSD_INCLUDE opensubdiv/far/topologyRefiner.h REQUIRED)
find_library(OSD_CPU_LIB osdCPU REQUIRED)
if(ECMAPS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

set(ECMAPS_WARNINGS -Wall -Wextra)
add_library(ecmaps_core STATIC
  native/src/validate.cpp
  native/src/repair.cpp
  native/src/mesh.cpp
  native/src/features.cpp
  native/src/quadric.cpp
  native/src/flatten.cpp
  native/src/surface_map.cpp
  native/src/hierarchy.cpp
  native/src/metrics.cpp
  native/src/parameterize.cpp
  native/src/loop_smooth.cpp
  native/src/backmap.cpp
  native/src/inverse_map.cpp
  native/src/edge_classification.cpp
  native/src/remesh.cpp
  native/src/vertex_removal.cpp
  native/src/relax.cpp
  native/src/fold_check.cpp)
target_include_directories(ecmaps_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/native/include>
                                              $<INSTALL_INTERFACE:include> PRIVATE ${OSD_INCLUDE})
target_link_libraries(ecmaps_core PUBLIC Eigen3::Eigen Threads::Threads ${OSD_CPU_LIB})
target_compile_options(ecmaps_core PRIVATE ${ECMAPS_WARNINGS})
add_library(ecmaps::core ALIAS ecmaps_core)

# The core for C++ users: `cmake --install` puts the library, the headers and
# ecmapsTargets.cmake (target ecmaps::core) under the prefix; from a build
# tree, include(<build>/ecmapsTargets.cmake).
install(TARGETS ecmaps_core EXPORT ecmapsTargets ARCHIVE DESTINATION lib)
install(DIRECTORY native/include/ecmaps DESTINATION include)
install(EXPORT ecmapsTargets NAMESPACE ecmaps:: DESTINATION lib/cmake/ecmaps)
export(EXPORT ecmapsTargets NAMESPACE ecmaps:: FILE "${CMAKE_BINARY_DIR}/ecmapsTargets.cmake")
set_target_properties(ecmaps_core PROPERTIES EXPORT_NAME core)
# find_package(ecmaps) from a build tree or an install: the dependencies, then the target.
string(CONCAT ECMAPS_CONFIG "include(CMakeFindDependencyMacro)\nfind_dependency(Eigen3 3.3 NO_MODULE)\n"
                  "find_dependency(Threads)\ninclude(\"\${CMAKE_CURRENT_LIST_DIR}/ecmapsTargets.cmake\")\n")
file(WRITE "${CMAKE_BINARY_DIR}/ecmapsConfig.cmake" "${ECMAPS_CONFIG}")
install(FILES "${CMAKE_BINARY_DIR}/ecmapsConfig.cmake" DESTINATION lib/cmake/ecmaps)

if(ECMAPS_PYTHON)
# The module is built for CPython 3.11, the interpreter of Blender 3.4 and 4.5.
set(Python_FIND_VIRTUALENV FIRST)
find_package(Python 3.11 EXACT REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir OUTPUT_VARIABLE pybind11_DIR
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE pybind11_found)
if(NOT pybind11_found EQUAL 0)
  message(FATAL_ERROR "pybind11 is missing for ${Python_EXECUTABLE}: run scripts/install-deps.sh")
endif()
find_package(pybind11 CONFIG REQUIRED)

# The Python package: addon/ + _core + the extension manifest.
set(PKG_DIR "${CMAKE_BINARY_DIR}/ecmaps")
pybind11_add_module(_core
  native/python/module.cpp
  native/python/bind_validate.cpp
  native/python/bind_parameterize.cpp
  native/python/bind_loop_smooth.cpp
  native/python/bind_inverse_map.cpp)
target_link_libraries(_core PRIVATE ecmaps_core)
target_compile_options(_core PRIVATE ${ECMAPS_WARNINGS})
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PKG_DIR}")

file(GLOB_RECURSE ADDON_FILES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/addon/*.py")
set(PKG_STAMP "${CMAKE_BINARY_DIR}/package.stamp")
add_custom_command(
  OUTPUT "${PKG_STAMP}"
  COMMAND ${CMAKE_COMMAND} -E copy_directory "${CMAKE_SOURCE_DIR}/addon" "${PKG_DIR}"
  COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_SOURCE_DIR}/blender_manifest.toml" "${PKG_DIR}/blender_manifest.toml"
  COMMAND ${CMAKE_COMMAND} -E touch "${PKG_STAMP}"
  DEPENDS ${ADDON_FILES} "${CMAKE_SOURCE_DIR}/blender_manifest.toml"
  COMMENT "Assembling the ecmaps package")
set(ZIP "${CMAKE_BINARY_DIR}/ecmaps-${PROJECT_VERSION}.zip")
add_custom_command(
  OUTPUT "${ZIP}"
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_SOURCE_DIR}/scripts/make_zip.py" "${PKG_DIR}" "${ZIP}"
  DEPENDS "${PKG_STAMP}" _core "${CMAKE_SOURCE_DIR}/scripts/make_zip.py"
  COMMENT "Packing ${ZIP}")
add_custom_target(package ALL DEPENDS "${PKG_STAMP}" "${ZIP}")
endif()  # ECMAPS_PYTHON

if(ECMAPS_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  file(GLOB NATIVE_TESTS CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/native/test_*.cpp")
  add_executable(ecmaps_tests ${NATIVE_TESTS})
  target_link_libraries(ecmaps_tests PRIVATE ecmaps_core GTest::gtest_main)
  target_compile_options(ecmaps_tests PRIVATE ${ECMAPS_WARNINGS})
  include(GoogleTest)
  gtest_discover_tests(ecmaps_tests DISCOVERY_TIMEOUT 60)
endif()

# libFuzzer target (clang only): make fuzz / make test configure build-fuzz/ with it.
option(ECMAPS_FUZZ "Build the libFuzzer target (needs clang)" OFF)
if(ECMAPS_FUZZ)
  add_executable(ecmaps_fuzz native/fuzz/fuzz_pipeline.cpp)
  target_link_libraries(ecmaps_fuzz PRIVATE ecmaps_core)
  target_compile_options(ecmaps_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(ecmaps_fuzz PRIVATE -fsanitize=fuzzer)
endif()

if(ECMAPS_BENCH)
  find_package(benchmark QUIET)
  find_path(MESHOPT_INCLUDE meshoptimizer.h)
  find_library(MESHOPT_LIB meshoptimizer)
  if(benchmark_FOUND AND MESHOPT_INCLUDE AND MESHOPT_LIB)
    add_executable(ecmaps_bench native/bench/bench_parameterize.cpp)
    target_include_directories(ecmaps_bench PRIVATE ${MESHOPT_INCLUDE})
    target_link_libraries(ecmaps_bench PRIVATE ecmaps_core benchmark::benchmark ${MESHOPT_LIB})
  else()
    message(STATUS "Google Benchmark or meshoptimizer not found: benchmarks skipped")
  endif()
endif()
