# test_app: the parts of fjm_app that run without DDS traffic (the Linux real-time functions:
# flag parsing, the fallback when the kernel refuses, the deadline arithmetic, the periodic wait).
add_executable(test_app test_realtime.cpp)
target_link_libraries(test_app PRIVATE fjm_app GTest::gtest_main)
gtest_discover_tests(test_app PROPERTIES LABELS "app;unit" TIMEOUT 60)
