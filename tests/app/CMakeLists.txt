# test_app: fjm_app's helpers that run without DDS traffic (the Linux real-time helpers:
# flag parsing, the fallback when the kernel refuses, the deadline arithmetic, the periodic wait).
add_executable(test_app test_realtime.cpp)
target_link_libraries(test_app PRIVATE fjm_app GTest::gtest_main)
gtest_discover_tests(test_app PROPERTIES LABELS "app" TIMEOUT 60)
