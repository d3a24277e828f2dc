# test_nodes: the service nodes (plant, controller, memory) driven through the port's test double
# (fjm/nodes/testing.hpp): no DDS, no process. Every tests/nodes/test_*.cpp is part of it.
find_package(Threads REQUIRED)
file(GLOB FJM_NODE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_nodes ${FJM_NODE_TESTS})
target_link_libraries(test_nodes PRIVATE fjm_nodes fjm_scenario_io Threads::Threads GTest::gtest_main GTest::gmock)
# common/app's headers for fjm/app/serial_worker.hpp only (header-only: the memory's queue and
# worker thread); test_nodes links no fjm_app and no DDS library (tests/run.sh checks with ldd).
target_include_directories(test_nodes PRIVATE ${CMAKE_SOURCE_DIR}/tests/common ${CMAKE_SOURCE_DIR}/common/app/include)
target_compile_definitions(test_nodes PRIVATE
  FJM_SCENARIO_DIR="${CMAKE_SOURCE_DIR}/deploy/scenarios"
  FJM_FIXTURE_DIR="${CMAKE_SOURCE_DIR}/tests/fixtures")
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_nodes PROPERTIES LABELS nodes TIMEOUT 120)
