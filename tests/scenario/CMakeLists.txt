# test_scenario: scenario parsing, validation, canonical dump and hash (fjm_scenario_io + fjm_core).
include(GoogleTest)
find_package(GTest REQUIRED)

add_executable(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE fjm_scenario_io fjm_core GTest::gmock GTest::gtest_main)
# Relative to this directory (tests/scenario), so that the test also builds from a scratch tree.
target_include_directories(test_scenario PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_compile_definitions(test_scenario PRIVATE
  FJM_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../golden"
  FJM_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/scenarios"
  FJM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_scenario PROPERTIES LABELS scenario)
