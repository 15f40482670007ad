cmake_minimum_required(VERSION 3.20)
project(aquapath VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AQUAPATH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AQUAPATH_BUILD_BENCH "Build the Google Benchmark target" ON)
option(AQUAPATH_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AQUAPATH_BUILD_PROCESSES "Build the DDS processes and their system tests" ON)
option(AQUAPATH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies AQUAPATH_SANITIZE)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(AQUAPATH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AQUAPATH_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  set(AQUAPATH_SANITIZE ON)
  # Coverage feedback for the fuzzers in every library they reach.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(AQUAPATH_SANITIZE)
  # Undefined behaviour ends the process (a failed test), not a line on stderr.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)  # the install layout (cmake/install.cmake), also seen by the targets

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(idl)
if(AQUAPATH_BUILD_PROCESSES)
  add_subdirectory(dds)
  add_subdirectory(node)
  add_subdirectory(robot)
  add_subdirectory(planner_central)
  add_subdirectory(channel_emulator)
endif()

if(AQUAPATH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(AQUAPATH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# cmake --install, find_package(aquapath), cpack -G DEB.
include(cmake/install.cmake)
