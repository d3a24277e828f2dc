# The n-link arm: its dynamics and controller (fjm/core/arm.hpp, arm_controller.hpp). No DDS.
find_package(nlohmann_json REQUIRED)
add_executable(test_arm test_arm_dynamics.cpp test_arm_controller.cpp test_arm_scenario.cpp)
target_link_libraries(test_arm PRIVATE fjm_core fjm_scenario_io nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(test_arm PRIVATE FJM_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/golden"
  FJM_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/deploy/scenarios")
gtest_discover_tests(test_arm PROPERTIES LABELS "core;arm")
add_executable(fjm-arm-probe arm_probe.cpp)
target_link_libraries(fjm-arm-probe PRIVATE fjm_core)
