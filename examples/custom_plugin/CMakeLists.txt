# A program with its own OmniMapper plugin (a compass), run from YAML through
# the library's run loop. Standalone, against an installed OmniMapper:
#   cmake --install build --prefix /tmp/om-install
#   cmake -S examples/custom_plugin -B /tmp/custom -DCMAKE_PREFIX_PATH=/tmp/om-install
#   cmake --build /tmp/custom
#   /tmp/custom/omnimapper_custom_plugin examples/custom_plugin/compass_2d.yaml
# Inside the OmniMapper build (OMNIMAPPER_BUILD_EXAMPLES) it uses the
# in-tree targets and registers a ctest.
cmake_minimum_required(VERSION 3.25)
project(omnimapper_custom_plugin LANGUAGES CXX)

if(NOT TARGET omnimapper::runner)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  find_package(omnimapper 0.1 REQUIRED)
endif()

add_executable(omnimapper_custom_plugin main.cpp compass_plugin.cpp)
target_compile_features(omnimapper_custom_plugin PRIVATE cxx_std_17)
target_link_libraries(omnimapper_custom_plugin PRIVATE
  omnimapper::runner omnimapper::plugins omnimapper::io omnimapper::core)
target_compile_options(omnimapper_custom_plugin PRIVATE -Wall -Wextra -Wpedantic)

if(COMMAND omnimapper_prefer_fast_blas)
  omnimapper_prefer_fast_blas(omnimapper_custom_plugin)
endif()
if(OMNIMAPPER_BUILD_TESTS AND COMMAND omnimapper_add_test)
  add_test(NAME custom_plugin_example
           COMMAND omnimapper_custom_plugin ${CMAKE_CURRENT_SOURCE_DIR}/compass_2d.yaml
                   --output ${CMAKE_CURRENT_BINARY_DIR}/out)
  set_tests_properties(custom_plugin_example PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "status: +ok")
endif()
