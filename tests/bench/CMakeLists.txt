find_package(benchmark REQUIRED)
add_executable(fjm-bench-core bench_core.cpp)
target_link_libraries(fjm-bench-core PRIVATE fjm_core benchmark::benchmark)
