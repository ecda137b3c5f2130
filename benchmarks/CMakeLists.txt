# Google Benchmark kernels (not tests: run by hand, see docs/benchmarks.md).

# Factor evaluation with Jacobians, the inner loop of every solver iteration.
add_executable(factor_benchmark factor_benchmark.cpp)
target_link_libraries(factor_benchmark PRIVATE omnimapper::core benchmark::benchmark)
omnimapper_set_warnings(factor_benchmark)

# End to end: every pose graph of ../shared/data/posegraph through the CLI, in
# batch and incremental mode; rewrites its section of docs/benchmarks.md.
if(TARGET omnimapper)
  add_executable(posegraph_benchmark posegraph_benchmark.cpp)
  target_compile_definitions(posegraph_benchmark PRIVATE
    OMNIMAPPER_DATA_DEFAULT="${OMNIMAPPER_DATA}"
    OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    OMNIMAPPER_CLI="$<TARGET_FILE:omnimapper>")
  add_dependencies(posegraph_benchmark omnimapper)
  omnimapper_set_warnings(posegraph_benchmark)
endif()

# Our GICP against PCL's on the shared lidar pair (docs/benchmarks.md). PCL's
# registration, kdtree, features and search components are needed by this
# program only, so they are found here and not by the libraries.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
set(_omnimapper_log_level "${CMAKE_MESSAGE_LOG_LEVEL}")
if(NOT CMAKE_MESSAGE_LOG_LEVEL OR CMAKE_MESSAGE_LOG_LEVEL MATCHES "^(NOTICE|STATUS)$")
  set(CMAKE_MESSAGE_LOG_LEVEL WARNING)
endif()
find_package(PCL 1.13 QUIET COMPONENTS common io kdtree search features registration)
set(CMAKE_MESSAGE_LOG_LEVEL "${_omnimapper_log_level}")
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
if(TARGET pcl_registration)
  add_executable(registration_benchmark registration_benchmark.cpp)
  target_link_libraries(registration_benchmark PRIVATE omnimapper::registration pcl_common
                        pcl_kdtree pcl_search pcl_features pcl_registration)
  target_compile_definitions(registration_benchmark PRIVATE
    OMNIMAPPER_DATA_DEFAULT="${OMNIMAPPER_DATA}")
  omnimapper_set_warnings(registration_benchmark)
else()
  message(STATUS "PCL registration not found: registration_benchmark is not built")
endif()
if(TARGET registration_benchmark)
  # GCC 12 reports -Warray-bounds false positives inside Eigen's Umeyama as
  # instantiated by PCL's registration headers; our code is clean without this.
  target_compile_options(registration_benchmark PRIVATE -Wno-array-bounds)
endif()
