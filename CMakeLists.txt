cmake_minimum_required(VERSION 3.25)
project(clasp VERSION 0.1.0 LANGUAGES C CXX)

# --- build settings -----------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CLASP_NATIVE "Compile for this machine's ISA (-march=native: AVX-512 on the project machines)" ON)
option(CLASP_BUILD_TESTS "Build the test suite" ON)
option(CLASP_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
# Modules to build; a developer working on one module can configure a subset, e.g.
#   cmake -B build-index -DCLASP_MODULES="common;index"
set(CLASP_MODULES "common;sim;models;experiments;index;idl;server;client" CACHE STRING "Modules to build")

# -Wno-restrict: GCC 12 false positives on std::string concatenation at -O3 (GCC bug 105329).
add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter -Wno-restrict)
if(CLASP_NATIVE)
  add_compile_options(-march=native)
endif()
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O3)
endif()

# --- dependencies (all Debian 12 packages; see deploy/install-deps.sh) --------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(box2d 2.4 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)
if(CLASP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(CLASP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The repository root is the include root: #include "index/flat_index.h".
include_directories(${CMAKE_SOURCE_DIR})
set(CLASP_DATA_DIR ${CMAKE_SOURCE_DIR}/deploy/data)

foreach(module IN LISTS CLASP_MODULES)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(CLASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
