include(GoogleTest)

# omnimapper_add_test(name SOURCES ... LIBS ... LABELS ...)
# The data folder is passed as a compile definition; the environment
# variable OMNIMAPPER_DATA overrides it at run time (tests/test_data.h).
function(omnimapper_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE OMNIMAPPER_DATA_DEFAULT="${OMNIMAPPER_DATA}"
                             OMNIMAPPER_BINARY_DIR="${PROJECT_BINARY_DIR}")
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
add_subdirectory(fuzz)
