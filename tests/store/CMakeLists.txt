# test_store: fjm_store (SQLite) alone, no DDS: also built with FJM_BUILD_SERVICES=OFF.
find_package(SQLiteCpp REQUIRED)
add_executable(test_store test_store.cpp)
target_link_libraries(test_store PRIVATE fjm_store SQLiteCpp GTest::gtest_main)
target_include_directories(test_store PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
target_compile_definitions(test_store PRIVATE
  FJM_FIXTURE_DIR="${CMAKE_SOURCE_DIR}/tests/fixtures/history_v1")
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_store DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS store)
