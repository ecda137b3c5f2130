# A program with its own OmniMapper plugin (a compass), run from YAML through
# the library's run loop, and the same plugin as a plugin module
# (libomnimapper_compass.so) that the stock `omnimapper` program loads from
# compass_2d_module.yaml's `plugin_modules:`. Standalone, against an installed OmniMapper:
#   cmake --install build --prefix /tmp/om-install
#   cmake -S examples/custom_plugin -B /tmp/custom -DCMAKE_PREFIX_PATH=/tmp/om-install
#   cmake --build /tmp/custom
#   /tmp/custom/omnimapper_custom_plugin examples/custom_plugin/compass_2d.yaml
#   /tmp/om-install/bin/omnimapper run /tmp/custom/compass_2d_module.yaml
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

# The plugin module: the compass and the entry points, linking OmniMapper's
# core statically with its symbols kept local (core/plugin/plugin_module.h).
add_library(omnimapper_compass MODULE compass_module.cpp compass_plugin.cpp)
target_compile_features(omnimapper_compass PRIVATE cxx_std_17)
target_link_libraries(omnimapper_compass PRIVATE omnimapper::io omnimapper::core)
set_target_properties(omnimapper_compass PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
target_link_options(omnimapper_compass PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--no-undefined")
target_compile_options(omnimapper_compass PRIVATE -Wall -Wextra -Wpedantic)
# compass_2d.yaml with the module added and the data path made absolute,
# written beside the module (plugin_modules paths are relative to the config).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/compass_2d.yaml _compass_config)
string(REPLACE "path: data " "path: ${CMAKE_CURRENT_SOURCE_DIR}/data " _compass_config
       "${_compass_config}")
string(REPLACE "dir: custom_plugin_output" "dir: custom_plugin_module_output" _compass_config
       "${_compass_config}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/compass_2d_module.yaml
     "# Written by examples/custom_plugin/CMakeLists.txt from compass_2d.yaml: run it with the\n"
     "# stock program, `omnimapper run compass_2d_module.yaml`.\n"
     "plugin_modules: [libomnimapper_compass.so]   # relative to this file\n"
     "${_compass_config}")

if(COMMAND omnimapper_prefer_fast_blas)
  omnimapper_prefer_fast_blas(omnimapper_custom_plugin)
endif()
if(OMNIMAPPER_BUILD_TESTS AND COMMAND omnimapper_add_test)
  add_test(NAME custom_plugin_example
           COMMAND omnimapper_custom_plugin ${CMAKE_CURRENT_SOURCE_DIR}/compass_2d.yaml
                   --output ${CMAKE_CURRENT_BINARY_DIR}/out)
  set_tests_properties(custom_plugin_example PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "status: +ok")
  if(TARGET omnimapper)
    add_test(NAME custom_plugin_module_example
             COMMAND omnimapper run ${CMAKE_CURRENT_BINARY_DIR}/compass_2d_module.yaml
                     --output ${CMAKE_CURRENT_BINARY_DIR}/module_out)
    set_tests_properties(custom_plugin_module_example PROPERTIES LABELS unit
      PASS_REGULAR_EXPRESSION "status: +ok")
    add_dependencies(omnimapper_custom_plugin omnimapper_compass)
  endif()
endif()
