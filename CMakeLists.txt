cmake_minimum_required(VERSION 3.22)
# C is needed for the Cyclone DDS types idlc generates (otherwise the .c is silently not compiled).
project(fjm_ailc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# No -ffast-math, no -march=native, no FMA contraction: the in-process simulator and the
# distributed services must produce bit-identical numbers from the same core code.
add_compile_options(-Wall -Wextra -ffp-contract=off)

option(FJM_BUILD_TESTS "Build the tests" ON)
option(FJM_BUILD_BENCH "Build the benchmarks" ON)
option(FJM_BUILD_SERVICES "Build the DDS services (needs Fast DDS)" ON)
# libFuzzer targets (tests/fuzz): clang only, in a build directory of their own
# (tests/fuzz/run_fuzz.sh). Every library is then instrumented for coverage and built with
# ASan + UBSan, so this build is for fuzzing only.
option(FJM_BUILD_FUZZ "Build the libFuzzer targets (clang; ASan + UBSan everywhere)" OFF)
if(FJM_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FJM_BUILD_FUZZ needs clang: CC=clang-14 CXX=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The wire types first: the DDS libraries in common/ link them.
if(FJM_BUILD_SERVICES)
  add_subdirectory(idl)
endif()
add_subdirectory(common)
add_subdirectory(services)
if(FJM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FJM_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
add_subdirectory(deploy)
if(FJM_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
