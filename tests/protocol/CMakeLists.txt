add_executable(test_protocol test_protocol.cpp)
target_link_libraries(test_protocol PRIVATE fjm_protocol GTest::gtest_main)
gtest_discover_tests(test_protocol PROPERTIES LABELS "protocol;unit")
