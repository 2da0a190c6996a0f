cmake_minimum_required(VERSION 3.20)
# C is enabled because VTK's package config needs it.
project(radiosity VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RAD_BUILD_TESTS "Build the GoogleTest suites" ON)
option(RAD_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(RAD_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RadDependencies)
include(RadWarnings)

add_subdirectory(meshing)
add_subdirectory(solver)
add_subdirectory(viewer)
add_subdirectory(render)
add_subdirectory(apps/radiosity)

if(RAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RAD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
