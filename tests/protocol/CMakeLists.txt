add_executable(test_protocol test_protocol.cpp)
target_link_libraries(test_protocol PRIVATE fjm_protocol GTest::gtest_main)
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_protocol PROPERTIES LABELS protocol)
