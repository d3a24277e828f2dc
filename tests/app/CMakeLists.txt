# test_app: the parts of fjm_app that run without DDS traffic (the Linux real-time functions:
# flag parsing, the fallback when the kernel refuses, the deadline arithmetic, the periodic wait).
add_executable(test_app test_realtime.cpp)
target_link_libraries(test_app PRIVATE fjm_app GTest::gtest_main)
# The tier: the directory's LABELS (gtest_discover_tests keeps only the first of a list).
set_property(DIRECTORY PROPERTY LABELS unit)
gtest_discover_tests(test_app PROPERTIES LABELS app TIMEOUT 60)
