cmake_minimum_required(VERSION 3.20)
project(ctfit VERSION 0.1.0 DESCRIPTION "Cook-Torrance material fitting from sphere images" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(CTFIT_BUILD_TESTS "Build the tests" ON)
option(CTFIT_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(OpenImageIO REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Warnings live in one INTERFACE target every ctfit target links.
add_library(ctfit_warnings INTERFACE)
target_compile_options(ctfit_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

configure_file(include/ctfit/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/ctfit/version.h @ONLY)

add_subdirectory(src)

if(CTFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CTFIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
