cmake_minimum_required(VERSION 3.25)
project(mosearch_engine VERSION 0.1.0 LANGUAGES CXX)

# Motion-search game-engine module. See README.md for the layout; every library is
# one folder and one target, and the link lists below are the dependency graph.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The fuzz build (tools/fuzz.sh) is a build folder of its own, with clang: the importers, the
# libraries they link and the libFuzzer targets in tests/fuzz, nothing else.
option(ENGINE_FUZZ "Build only the libFuzzer targets (tests/fuzz) and what they link; needs clang" OFF)
if(ENGINE_FUZZ)
  set(ENGINE_BUILD_TESTS OFF)
  set(ENGINE_BUILD_SAMPLES OFF)
  set(ENGINE_BUILD_BENCH OFF)
endif()
option(ENGINE_BUILD_TESTS   "Build the GoogleTest suites" ON)
option(ENGINE_BUILD_SAMPLES "Build the samples" ON)
option(ENGINE_BUILD_BENCH   "Build the benchmarks in bench/" ON)
set(ENGINE_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(engine_helpers)
include(engine_dependencies)

if(ENGINE_SANITIZE)
  string(REPLACE "," ";" _sanitizers "${ENGINE_SANITIZE}")
  foreach(_s IN LISTS _sanitizers)
    add_compile_options(-fsanitize=${_s})
    add_link_options(-fsanitize=${_s})
  endforeach()
  add_compile_options(-fno-omit-frame-pointer -fno-sanitize-recover=all)
endif()
if(ENGINE_FUZZ)
  include(engine_fuzz)
endif()

# Where tests and benchmarks find the real recordings (never copied into the project).
set(ENGINE_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real test data folder; ENGINE_DATA_DIR in the environment overrides it at run time")
set(ENGINE_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

if(NOT ENGINE_FUZZ)
  add_subdirectory(shaders)
endif()
add_subdirectory(engine)
add_subdirectory(modules)

if(ENGINE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ENGINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ENGINE_BUILD_SAMPLES)
  add_subdirectory(samples)
endif()
if(ENGINE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(NOT ENGINE_FUZZ)
  add_subdirectory(tools)
endif()
