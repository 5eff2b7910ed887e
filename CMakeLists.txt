cmake_minimum_required(VERSION 3.20)
project(plushie VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(PLUSHIE_BUILD_TESTS "Build the doctest suite" ON)
option(PLUSHIE_BUILD_PERF "Build the benchmarks in perf/" ON)
option(PLUSHIE_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang)" OFF)
if(PLUSHIE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PLUSHIE_BUILD_FUZZERS needs clang++ (libFuzzer)")
  endif()
  # Everything is instrumented for coverage and checked by ASan and UBSan; only the fuzz targets link the
  # fuzzer's main. vptr is left out: TBB's flow graph headers trip its downcast check on their own.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(TBB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)          # no version: Debian's package ships no version file
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CGAL 5.5 REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(engine)
add_subdirectory(ops)
add_subdirectory(frontends)

if(PLUSHIE_BUILD_TESTS)
  find_package(doctest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PLUSHIE_BUILD_PERF)
  add_subdirectory(perf)
endif()
if(PLUSHIE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
