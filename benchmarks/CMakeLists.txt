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
