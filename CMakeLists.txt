cmake_minimum_required(VERSION 3.25)
project(declash VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(DECLASH_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(DECLASH_ENABLE_AVX2 "Compile everything for x86-64-v3 (AVX2, x86-64 only); kernels dispatch at run time anyway" OFF)
option(DECLASH_FP_CONTRACT_OFF "Forbid FMA contraction so every ISA gives the same bits" ON)
option(DECLASH_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DECLASH_BUILD_PERF "Build the Google Benchmark programs" ON)
option(DECLASH_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(DECLASH_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev; skipped when absent)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

# the engine version and commit go into provenance
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE DECLASH_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DECLASH_GIT_COMMIT)
  set(DECLASH_GIT_COMMIT "unknown")
endif()

add_library(declash_warnings INTERFACE)
target_compile_options(declash_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Wno-sign-conversion
  # GCC 12 false positives inside libstdc++ std::string at -O3 (GCC bug 105329)
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(DECLASH_WARNINGS_AS_ERRORS)
  target_compile_options(declash_warnings INTERFACE -Werror)
endif()

# -fno-math-errno lets GCC vectorise sqrt (DESIGN §5); no -ffast-math: NaN checks and bits must hold.
add_compile_options(-fno-math-errno)
if(DECLASH_FP_CONTRACT_OFF)
  add_compile_options(-ffp-contract=off)
endif()
# x86-64 gets a second, x86-64-v3 kernel variant (engine/CMakeLists.txt); every other target (aarch64
# and the rest) builds the portable baseline only. Decided by the target, so a cross build is right too.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_SIZEOF_VOID_P EQUAL 8)
  set(DECLASH_TARGET_X86_64 ON)
else()
  set(DECLASH_TARGET_X86_64 OFF)
endif()
if(DECLASH_ENABLE_AVX2)
  if(NOT DECLASH_TARGET_X86_64)
    message(FATAL_ERROR "DECLASH_ENABLE_AVX2 needs an x86-64 target (this one is ${CMAKE_SYSTEM_PROCESSOR})")
  endif()
  add_compile_options(-march=x86-64-v3)
endif()

# RelWithDebInfo keeps DECLASH_ASSERT (no NDEBUG), as Box2D does; Release drops it. The sanitizer presets
# set -O2 -g1: line tables are all their reports need, and their builds are the longest CI steps.
set(DECLASH_OPT_FLAGS "-O3 -g" CACHE STRING "RelWithDebInfo's optimisation and debug-information flags")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "${DECLASH_OPT_FLAGS}")
set(CMAKE_C_FLAGS_RELWITHDEBINFO "${DECLASH_OPT_FLAGS}")

include_directories(${CMAKE_SOURCE_DIR})

# The Python module is a shared object that links the static libraries, so everything is position
# independent; -fno-semantic-interposition keeps GCC inlining across functions as it does without -fPIC.
if(DECLASH_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

add_subdirectory(engine)
if(EXISTS ${CMAKE_SOURCE_DIR}/io/CMakeLists.txt)
  add_subdirectory(io)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/datasets/CMakeLists.txt)
  add_subdirectory(datasets)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/report/CMakeLists.txt)
  add_subdirectory(report)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

if(DECLASH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(DECLASH_BUILD_PYTHON AND EXISTS ${CMAKE_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()
if(DECLASH_BUILD_PERF AND EXISTS ${CMAKE_SOURCE_DIR}/perf/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(perf)
endif()
if(DECLASH_BUILD_FUZZERS AND EXISTS ${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()
