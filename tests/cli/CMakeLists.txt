# test_cli: fjm_cli (exit-code table, command-line parsing, the catch-all, shell quoting). No DDS.
add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE fjm_cli GTest::gtest_main)
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_cli PROPERTIES LABELS cli)
