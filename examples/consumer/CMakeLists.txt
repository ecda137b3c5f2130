# A standalone program that uses an installed OmniMapper through its exported
# CMake package. Build it against an install prefix:
#   cmake --install build --prefix /tmp/om-install
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=/tmp/om-install
#   cmake --build /tmp/consumer && /tmp/consumer/omnimapper_consumer
cmake_minimum_required(VERSION 3.25)
project(omnimapper_consumer LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(omnimapper 0.1 REQUIRED)
message(STATUS "Found omnimapper ${omnimapper_VERSION} in ${omnimapper_DIR}")

add_executable(omnimapper_consumer main.cpp)
target_link_libraries(omnimapper_consumer PRIVATE omnimapper::core omnimapper::backend omnimapper::io)
target_compile_options(omnimapper_consumer PRIVATE -Wall -Wextra -Wpedantic)
