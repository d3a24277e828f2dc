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
