cmake_minimum_required(VERSION 3.25)
project(omnimapper VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Modular, multimodal SLAM on a factor graph")

# Release by default, but only when nothing was asked for (never forced).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(OMNIMAPPER_BUILD_TESTS "Build the unit and dataset tests" ON)
option(OMNIMAPPER_BUILD_BENCHMARKS "Build the benchmark programs" ON)
option(OMNIMAPPER_BUILD_APPS "Build the omnimapper command-line program" ON)
option(OMNIMAPPER_BUILD_EXAMPLES "Build examples/custom_plugin (and its ctest)" ON)
option(OMNIMAPPER_TSAN "Build with ThreadSanitizer" OFF)
option(OMNIMAPPER_ASAN "Build with AddressSanitizer and UBSan" OFF)
option(OMNIMAPPER_FUZZ "Build the libFuzzer programs of tests/fuzz (clang; scripts/fuzz.sh)" OFF)
set(OMNIMAPPER_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of the shared public datasets (tests read it; OMNIMAPPER_DATA in the environment overrides)")

option(OMNIMAPPER_PREFER_OPENBLAS "Link OpenBLAS into the executables (faster than Debian's ATLAS for CHOLMOD)" ON)
if(OMNIMAPPER_PREFER_OPENBLAS)
  find_library(OMNIMAPPER_OPENBLAS_LIBRARY NAMES libopenblas.so.0 openblas)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(OmnimapperWarnings)
include(GNUInstallDirs)

# Sanitizer builds want symbolised stack traces, not a debugger: line tables
# only (clang's -gline-tables-only) cost a fraction of full debug information
# to compile, which is what keeps CI's sanitizer job inside its budget.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(_omnimapper_sanitizer_debug -gline-tables-only)
else()
  set(_omnimapper_sanitizer_debug -g1)
endif()
if(OMNIMAPPER_TSAN)
  add_compile_options(-fsanitize=thread ${_omnimapper_sanitizer_debug} -O1)
  add_link_options(-fsanitize=thread)
endif()
if(OMNIMAPPER_ASAN)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      ${_omnimapper_sanitizer_debug})
  add_link_options(-fsanitize=address,undefined)
endif()
# Fuzzing: every library gets libFuzzer's coverage instrumentation plus ASan
# and UBSan (UB aborts, so it counts as a crash); libstdc++'s assertions catch
# out-of-range indexing inside a vector's capacity. The fuzz_* programs add
# -fsanitize=fuzzer at link time (tests/fuzz/CMakeLists.txt). With tests on,
# the same build is CI's ASan + UBSan job: coverage instrumentation without
# libFuzzer's runtime is inert in an ordinary test program, so one clang
# build serves the unit tests and the fuzz programs (scripts/test.sh).
if(OMNIMAPPER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "OMNIMAPPER_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer ${_omnimapper_sanitizer_debug} -O1
                      -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
# .bz2 logs and graphs (the Radish raw CARMEN logs), read by io::LineSource.
find_package(BZip2 REQUIRED)
# JSON reports (eval/json_report.h: eval, optimize and run reports).
find_package(nlohmann_json 3 REQUIRED)
# Images (the tum_rgbd reader) and point clouds (the pcd_sequence reader); only
# the plugin targets that use them link them, privately.
# features2d (ORB) and calib3d (PnP RANSAC): rgbd_odometry's loop closure.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc features2d calib3d)
# TSDF integration and marching cubes (Debian's libopen3d-dev 0.16): the
# tsdf_mesh output plugin only, linked privately.
find_package(Open3D REQUIRED)
# PCL's config looks for every optional dependency of pcl_io; VTK alone takes
# most of the configure time and would add ~40 VTK libraries to every program
# that links the plugins, for features we do not use (PCDReader needs none), so
# it is not searched. PCL's status lines and its "** WARNING ** ... disabled"
# notices (optional grabbers) are hidden unless a verbose log level was asked
# for; real CMake warnings and errors still show.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
set(_omnimapper_log_level "${CMAKE_MESSAGE_LOG_LEVEL}")
if(NOT CMAKE_MESSAGE_LOG_LEVEL OR CMAKE_MESSAGE_LOG_LEVEL MATCHES "^(NOTICE|STATUS)$")
  set(CMAKE_MESSAGE_LOG_LEVEL WARNING)
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
set(CMAKE_MESSAGE_LOG_LEVEL "${_omnimapper_log_level}")
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
message(STATUS "Found PCL ${PCL_VERSION} (common, io; VTK not searched)")
# Header-only k-d trees and hash maps for 3D registration (src/registration).
find_package(nanoflann REQUIRED)
find_package(tsl-robin-map REQUIRED)

add_subdirectory(src/core)
add_subdirectory(src/backend)
add_subdirectory(src/io)
add_subdirectory(src/registration)
add_subdirectory(plugins)
add_subdirectory(src/runner)
add_subdirectory(src/eval)
add_subdirectory(src/sim)
add_subdirectory(src/report)
if(OMNIMAPPER_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_subdirectory(apps/omnimapper)
endif()

# Python bindings (python/, docs/python.md), on by default when pybind11 is
# installed. The interpreter defaults to Debian's /usr/bin/python3 (a pyenv
# shim first on PATH would otherwise be found, and the module would not
# match the python3 the tests and users run); -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the bindings")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(OMNIMAPPER_BUILD_PYTHON "Build the Python bindings (pybind11)" ${pybind11_FOUND})
if(OMNIMAPPER_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "OMNIMAPPER_BUILD_PYTHON is ON but pybind11 (pybind11-dev) or Python 3 "
                        "(python3-dev) was not found")
  endif()
  add_subdirectory(python)
endif()

if(OMNIMAPPER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(OMNIMAPPER_FUZZ AND NOT OMNIMAPPER_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
if(OMNIMAPPER_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
if(OMNIMAPPER_BUILD_EXAMPLES)
  add_subdirectory(examples/custom_plugin)
endif()

# ---- install and the exported package ------------------------------------
install(DIRECTORY include/omnimapper DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT omnimapperTargets NAMESPACE omnimapper::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omnimapper)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/omnimapperConfig.cmake.in
  "${PROJECT_BINARY_DIR}/omnimapperConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omnimapper)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/omnimapperConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/omnimapperConfig.cmake"
              "${PROJECT_BINARY_DIR}/omnimapperConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/omnimapper)
