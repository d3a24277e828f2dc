find_package(nlohmann_json REQUIRED)
add_executable(test_core
  test_golden.cpp
  test_equations.cpp
  test_fastmath.cpp
  test_laws.cpp
  test_report.cpp
  test_nonfinite.cpp
  test_sensor.cpp
  test_lasting_learning.cpp
  test_identifier.cpp
  test_learning_mode.cpp
  test_reference_ramp.cpp
)
target_link_libraries(test_core PRIVATE fjm_core fjm_scenario_io nlohmann_json::nlohmann_json
  GTest::gtest_main GTest::gmock)
target_include_directories(test_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_compile_definitions(test_core PRIVATE FJM_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/tests/golden")
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_core PROPERTIES LABELS core)
