# test_store: fjm_store (SQLite) alone. test_memory_service: the fjm-memory binary over DDS.
find_package(SQLiteCpp REQUIRED)
find_package(Threads REQUIRED)

# test_store needs no DDS: also built with FJM_BUILD_SERVICES=OFF (tests/sim adds this
# directory then).
add_executable(test_store ${CMAKE_CURRENT_SOURCE_DIR}/test_store.cpp)
target_link_libraries(test_store PRIVATE fjm_store SQLiteCpp GTest::gtest_main)
target_include_directories(test_store PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
target_compile_definitions(test_store PRIVATE
  FJM_FIXTURE_DIR="${CMAKE_SOURCE_DIR}/tests/fixtures/history_v1")
gtest_discover_tests(test_store DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300 LABELS memory)
if(NOT FJM_BUILD_SERVICES)
  return()
endif()

add_executable(test_memory_service test_memory_service.cpp)
target_link_libraries(test_memory_service PRIVATE
  fjm_store fjm_protocol fjm_transport fjm_scenario_io SQLiteCpp Threads::Threads GTest::gtest_main)
target_compile_definitions(test_memory_service PRIVATE
  FJM_MEMORY_EXE="$<TARGET_FILE:fjm-memory>"
  FJM_PROFILE_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/fjm_fastdds_profiles.xml")
add_dependencies(test_memory_service fjm-memory)
gtest_discover_tests(test_memory_service DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300
                     LABELS "memory;dds")
target_include_directories(test_memory_service PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
