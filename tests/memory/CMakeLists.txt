# test_memory_service: the fjm-memory binary over DDS (a process per test, its own domain id:
# tests/common/test_domain.hpp).
find_package(SQLiteCpp REQUIRED)
find_package(Threads REQUIRED)
add_executable(test_memory_service test_memory_service.cpp)
target_link_libraries(test_memory_service PRIVATE
  fjm_store fjm_protocol fjm_transport fjm_scenario_io SQLiteCpp Threads::Threads GTest::gtest_main)
target_compile_definitions(test_memory_service PRIVATE
  FJM_MEMORY_EXE="$<TARGET_FILE:fjm-memory>"
  FJM_PROFILE_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/fjm_fastdds_profiles.xml")
add_dependencies(test_memory_service fjm-memory)
# The tier and dds: the directory's LABELS (gtest_discover_tests keeps only the first label
# of a list).
set_property(DIRECTORY PROPERTY LABELS service dds)
gtest_discover_tests(test_memory_service DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300
                     LABELS memory)
target_include_directories(test_memory_service PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
