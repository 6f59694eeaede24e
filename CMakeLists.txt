# EC-MAPS: builds the native core (the static library ecmaps_core, exported as
# the CMake target ecmaps::core) and, with ECMAPS_PYTHON (on by default), the
# Python module ecmaps._core and the package folder build/ecmaps/ (importable
# with PYTHONPATH=build). The wheels and the Blender zips are made from this
# project by scikit-build-core (pyproject.toml) and scripts/dist.py (make build).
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
# ECMAPS_CORE_DIR: a build tree of this project whose ecmaps::core (its
# ecmapsTargets.cmake) is linked instead of compiling the core once more; make
# build passes build/ to the wheel builds, so that three interpreters cost one
# core. Empty (the default, and any pip install from source): build it here.
set(ECMAPS_CORE_DIR "" CACHE PATH "Build tree with a prebuilt ecmaps::core (empty: build the core)")
if(ECMAPS_CORE_DIR)
  if(NOT EXISTS "${ECMAPS_CORE_DIR}/ecmapsTargets.cmake")
    message(FATAL_ERROR "ECMAPS_CORE_DIR=${ECMAPS_CORE_DIR} has no ecmapsTargets.cmake: build it first")
  endif()
  include("${ECMAPS_CORE_DIR}/ecmapsTargets.cmake")
  message(STATUS "ecmaps::core from ${ECMAPS_CORE_DIR}")
else()
  add_library(ecmaps_core STATIC
    native/src/validate.cpp
    native/src/repair.cpp
    native/src/mesh.cpp
    native/src/features.cpp
    native/src/quadric.cpp
    native/src/flatten.cpp
    native/src/locality.cpp
    native/src/surface_map.cpp
    native/src/threads.cpp
    native/src/hierarchy.cpp
    native/src/metrics.cpp
    native/src/parameterize.cpp
    native/src/loop_smooth.cpp
    native/src/forward_map.cpp
    native/src/base_charts.cpp
    native/src/backmap.cpp
    native/src/inverse_map.cpp
    native/src/overlay.cpp
    native/src/edge_classification.cpp
    native/src/remesh.cpp
    native/src/untangle.cpp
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
endif()

if(ECMAPS_PYTHON)
# The CPython the module is built for: ECMAPS_PYTHON_VERSION (X.Y) picks it
# exactly (3.11 by default, the venv's, as PYTHONPATH=build and the test suites
# use it); empty takes the interpreter found (Python_EXECUTABLE), which is how
# scikit-build-core builds one wheel per interpreter.
if(SKBUILD)
  set(ECMAPS_PYTHON_VERSION_DEFAULT "")
else()
  set(ECMAPS_PYTHON_VERSION_DEFAULT "3.11")
endif()
set(ECMAPS_PYTHON_VERSION "${ECMAPS_PYTHON_VERSION_DEFAULT}" CACHE STRING
    "CPython version X.Y to build ecmaps._core for (empty: the one Python_EXECUTABLE is)")
set(Python_FIND_VIRTUALENV FIRST)
if(ECMAPS_PYTHON_VERSION)
  find_package(Python ${ECMAPS_PYTHON_VERSION} EXACT REQUIRED COMPONENTS Interpreter Development.Module)
else()
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
endif()
message(STATUS "ecmaps._core for CPython ${Python_VERSION} (${Python_EXECUTABLE})")
execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir OUTPUT_VARIABLE pybind11_DIR
                OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE pybind11_found)
if(NOT pybind11_found EQUAL 0)
  message(FATAL_ERROR "pybind11 is missing for ${Python_EXECUTABLE}: run scripts/install-deps.sh")
endif()
find_package(pybind11 CONFIG REQUIRED)

# The Python package: addon/ + _core.
set(PKG_DIR "${CMAKE_BINARY_DIR}/ecmaps")
pybind11_add_module(_core
  native/python/module.cpp
  native/python/bind_validate.cpp
  native/python/bind_parameterize.cpp
  native/python/bind_loop_smooth.cpp
  native/python/bind_inverse_map.cpp)
target_link_libraries(_core PRIVATE ecmaps::core)
target_compile_options(_core PRIVATE ${ECMAPS_WARNINGS})
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PKG_DIR}")

# The wheel's content (component "python", the only one scikit-build-core
# installs): the whole package ecmaps, Python sources and _core.
install(TARGETS _core LIBRARY DESTINATION ecmaps COMPONENT python)
install(DIRECTORY addon/ DESTINATION ecmaps COMPONENT python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)

if(NOT SKBUILD)
  # build/ecmaps/ as a package folder beside _core, for PYTHONPATH=build.
  file(GLOB_RECURSE ADDON_FILES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/addon/*.py")
  set(PKG_STAMP "${CMAKE_BINARY_DIR}/package.stamp")
  add_custom_command(
    OUTPUT "${PKG_STAMP}"
    COMMAND ${CMAKE_COMMAND} -E copy_directory "${CMAKE_SOURCE_DIR}/addon" "${PKG_DIR}"
    COMMAND ${CMAKE_COMMAND} -E touch "${PKG_STAMP}"
    DEPENDS ${ADDON_FILES}
    COMMENT "Assembling the ecmaps package")
  add_custom_target(package ALL DEPENDS "${PKG_STAMP}")
endif()
endif()  # ECMAPS_PYTHON

if(ECMAPS_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  file(GLOB NATIVE_TESTS CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/native/test_*.cpp")
  add_executable(ecmaps_tests ${NATIVE_TESTS})
  target_link_libraries(ecmaps_tests PRIVATE ecmaps::core GTest::gtest_main)
  target_compile_options(ecmaps_tests PRIVATE ${ECMAPS_WARNINGS})
  include(GoogleTest)
  gtest_discover_tests(ecmaps_tests DISCOVERY_TIMEOUT 60)
endif()

# libFuzzer target (clang only): make fuzz / make test configure build-fuzz/ with it.
option(ECMAPS_FUZZ "Build the libFuzzer target (needs clang)" OFF)
if(ECMAPS_FUZZ)
  add_executable(ecmaps_fuzz native/fuzz/fuzz_pipeline.cpp)
  target_link_libraries(ecmaps_fuzz PRIVATE ecmaps::core)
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
    target_link_libraries(ecmaps_bench PRIVATE ecmaps::core benchmark::benchmark ${MESHOPT_LIB})
  else()
    message(STATUS "Google Benchmark or meshoptimizer not found: benchmarks skipped")
  endif()
endif()
