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
# AddressSanitizer + UndefinedBehaviorSanitizer over ctfit's own code and
# tests (scripts/test-sanitizers, run by .ci/run beside the normal build).
option(CTFIT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# libFuzzer targets (clang only; scripts/fuzz): instruments ctfit's code for
# coverage and adds fuzz_<target> executables beside the replay tests.
option(CTFIT_FUZZ "Build the libFuzzer targets (clang)" OFF)

if(CTFIT_SANITIZE OR CTFIT_FUZZ)
  set(CTFIT_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_compile_options(${CTFIT_SANITIZERS})
  add_link_options(-fsanitize=address,undefined)
  # Eigen turns its malloc-is-aligned assumption off under AddressSanitizer
  # and then frees with a header the uninstrumented Ceres never wrote (a false
  # heap-buffer-overflow in ceres::GradientChecker::ProbeResults). glibc's and
  # ASan's malloc both align to 16 bytes, so keep the assumption on.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(CTFIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CTFIT_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(OpenImageIO REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# The Python module ctfit (src/python, python/ctfit), on where pybind11 is
# found; not in sanitizer or fuzz builds (a module would need the sanitizer
# runtime preloaded into Python). Debian's numpy and dask belong to the
# system interpreter, so it is the default over whatever python3 PATH finds.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
set(CTFIT_PYTHON_DEFAULT OFF)
if(NOT CTFIT_SANITIZE AND NOT CTFIT_FUZZ)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(pybind11_FOUND)
    set(CTFIT_PYTHON_DEFAULT ON)
  endif()
endif()
option(CTFIT_PYTHON "Build the Python module ctfit (pybind11)" ${CTFIT_PYTHON_DEFAULT})
if(CTFIT_PYTHON AND NOT pybind11_FOUND)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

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
