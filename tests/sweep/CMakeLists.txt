# fjm-sweep: the library's unit tests and the program against fjm-sim. No DDS.
add_executable(test_sweep test_sweep.cpp)
target_link_libraries(test_sweep PRIVATE fjm_sweep fjm_scenario_io fjm_core GTest::gtest_main)
target_compile_definitions(test_sweep PRIVATE FJM_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/deploy/scenarios")
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_sweep PROPERTIES LABELS sweep)
add_test(NAME sweep.cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli.sh)
set_tests_properties(sweep.cli PROPERTIES LABELS "sweep;unit" TIMEOUT 300
  ENVIRONMENT "FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>;FJM_SWEEP=$<TARGET_FILE:fjm-sweep>")
