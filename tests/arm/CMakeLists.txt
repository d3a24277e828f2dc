# The n-link arm: its dynamics, controller and scenario files (fjm/core/arm.hpp,
# arm_controller.hpp, fjm/scenario_io), and fjm-sim on an arm. No DDS; tier unit.
find_package(nlohmann_json REQUIRED)
set_property(DIRECTORY PROPERTY LABELS unit)
add_executable(test_arm test_arm_dynamics.cpp test_arm_controller.cpp test_arm_scenario.cpp)
target_link_libraries(test_arm PRIVATE fjm_core fjm_scenario_io nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(test_arm PRIVATE FJM_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/golden"
  FJM_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/deploy/scenarios")
gtest_discover_tests(test_arm PROPERTIES LABELS arm)
add_test(NAME arm.sim COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/arm_sim.sh)
set_tests_properties(arm.sim PROPERTIES LABELS "arm;sim" TIMEOUT 120
                     ENVIRONMENT "FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>")
# A probe of the test arms' figures and speed (not a test): fjm-arm-probe N ITERATIONS [KC].
add_executable(fjm-arm-probe arm_probe.cpp)
target_link_libraries(fjm-arm-probe PRIVATE fjm_core)
