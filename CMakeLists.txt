cmake_minimum_required(VERSION 3.18)
project(irtrack VERSION 0.1.0 LANGUAGES CXX)

# Core (engine + kernels) needs only a C++17 compiler and xsimd; the options below add the
# parts that need more (OpenCV for video and reference algorithms, GoogleTest, Benchmark).
option(IRTRACK_WITH_OPENCV "Build parts that use OpenCV (tools' video I/O, test references)" ON)
option(IRTRACK_WITH_ONNX "Build the ONNX converter (libonnx + protobuf; tools only)" ON)
option(IRTRACK_BUILD_TOOLS "Build the irtrack CLI" ON)
option(IRTRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(IRTRACK_BUILD_BENCH "Build the Google Benchmarks" ON)
option(IRTRACK_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(IRTRACK_WERROR "Treat warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Floating point is part of the contract: no fast-math, no implicit contraction into FMA
# (kernels write fma explicitly where they want it), so every ISA rounds the same way.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off -fno-fast-math)
if(IRTRACK_WERROR)
  add_compile_options(-Werror)
endif()

include(cmake/IrtrackIsa.cmake)
# xsimd is header-only; Debian's CMake package drags in an xtl link we do not use, so only
# its include directory is taken.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

if(IRTRACK_BUILD_FUZZ)
  # Every library the fuzz targets reach is instrumented: coverage for libFuzzer to steer by,
  # and AddressSanitizer / UBSan on the parsers themselves, not only on the target's file.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(kernels)
add_subdirectory(engine)
if(IRTRACK_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(IRTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IRTRACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
