# fjm-monitor (Cyclone DDS) reads what the Fast DDS services publish, all on 127.0.0.1.
# The test picks its own domain id (60 + pid % 40) unless FJM_TEST_DOMAIN is set.
if(TARGET fjm-monitor)
  # The printing and the $FJM_DOMAIN rule, without DDS: one ctest test (its own tier label
  # beside the service test of this directory).
  add_executable(test_monitor test_monitor.cpp)
  target_link_libraries(test_monitor PRIVATE fjm_monitor GTest::gtest_main)
  add_test(NAME monitor.printer COMMAND test_monitor)
  set_tests_properties(monitor.printer PROPERTIES LABELS "monitor;unit" TIMEOUT 60)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)  # the checker reads the memory's SQLite file
  add_test(NAME monitor.cyclone_reads_fastdds
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_reads_fastdds.sh)
  set_tests_properties(monitor.cyclone_reads_fastdds PROPERTIES
    LABELS "monitor;dds;service"
    TIMEOUT 300
    ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};PYTHON3=${Python3_EXECUTABLE}")
endif()
