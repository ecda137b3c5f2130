include(GoogleTest)

# omnimapper_add_test(name [USES_CLI] [USES_SOURCE_TREE] SOURCES ... LIBS ... LABELS ...)
# The data folder is passed as a compile definition; the environment
# variable OMNIMAPPER_DATA overrides it at run time (tests/test_data.h).
# USES_SOURCE_TREE: the test reads the source tree (configs/, docs/) through
#   OMNIMAPPER_SOURCE_DIR.
# USES_CLI: the test runs the omnimapper executable: it gets its path as
#   OMNIMAPPER_EXE (tests/cli_test_util.h), OMNIMAPPER_SOURCE_DIR, and builds after
#   it; without the program (OMNIMAPPER_BUILD_APPS=OFF) the test is not added.
function(omnimapper_add_test name)
  cmake_parse_arguments(ARG "USES_CLI;USES_SOURCE_TREE" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(ARG_USES_CLI AND NOT TARGET omnimapper)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE OMNIMAPPER_DATA_DEFAULT="${OMNIMAPPER_DATA}"
                             OMNIMAPPER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_USES_CLI)
    target_compile_definitions(${name} PRIVATE OMNIMAPPER_EXE="$<TARGET_FILE:omnimapper>")
    add_dependencies(${name} omnimapper)
  endif()
  if(ARG_USES_CLI OR ARG_USES_SOURCE_TREE)
    target_compile_definitions(${name} PRIVATE OMNIMAPPER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  omnimapper_set_warnings(${name})
  omnimapper_prefer_fast_blas(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
  # omnimapper_tests_<label> builds every test of that label (and what it needs), so
  # the sanitizer jobs of scripts/test.sh build only the unit tests.
  foreach(label IN LISTS ARG_LABELS)
    if(NOT TARGET omnimapper_tests_${label})
      add_custom_target(omnimapper_tests_${label})
    endif()
    add_dependencies(omnimapper_tests_${label} ${name})
  endforeach()
endfunction()

add_subdirectory(core)
add_subdirectory(backend)
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(mapper)
add_subdirectory(runner)
add_subdirectory(dataset)
add_subdirectory(sim)
add_subdirectory(apps)
add_subdirectory(registration)
add_subdirectory(plugins)
if(OMNIMAPPER_BUILD_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(report)
add_subdirectory(fuzz)
