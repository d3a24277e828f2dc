find_package(benchmark REQUIRED)
add_executable(fjm-bench-core bench_core.cpp)
target_link_libraries(fjm-bench-core PRIVATE fjm_core benchmark::benchmark)

# fjm-stall-probe: the machine's floor for the real-time mode (bench_realtime.sh runs it first)
add_executable(fjm-stall-probe stall_probe.cpp)
target_link_libraries(fjm-stall-probe PRIVATE fjm_app)
# its test: about 2 s of spinning, no DDS (tier unit)
add_test(NAME bench.stall_probe COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stall_probe_test.sh
  $<TARGET_FILE:fjm-stall-probe>)
set_tests_properties(bench.stall_probe PROPERTIES LABELS "bench;unit" TIMEOUT 60)

# fjm-arm-study: the arm's model-error and endurance studies (deploy/docs/arm.md).
find_package(CLI11 REQUIRED)
add_executable(fjm-arm-study arm_study.cpp)
target_link_libraries(fjm-arm-study PRIVATE fjm_scenario_io CLI11::CLI11)
