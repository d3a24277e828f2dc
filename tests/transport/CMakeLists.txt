# test_transport: fjm_transport (and fjm_transport_cyclone when Cyclone DDS is installed: the
# same typed tests on both vendors) + the generated types + the XML profiles.
# Needs the services' libraries (FJM_BUILD_SERVICES=ON; services/ is added before tests/).
if(NOT TARGET fjm_transport)
  message(STATUS "tests/transport skipped: fjm_transport is not built (FJM_BUILD_SERVICES=OFF)")
  return()
endif()
add_executable(test_transport test_transport.cpp)
target_link_libraries(test_transport PRIVATE fjm_transport GTest::gtest_main)
target_include_directories(test_transport PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
if(TARGET fjm_transport_cyclone)
  target_link_libraries(test_transport PRIVATE fjm_transport_cyclone)
  target_compile_definitions(test_transport PRIVATE FJM_HAVE_CYCLONEDDS
    FJM_CYCLONE_CONFIG="${CMAKE_SOURCE_DIR}/deploy/cyclonedds_loopback.xml")
endif()
target_compile_definitions(test_transport PRIVATE
  FJM_PROFILE_FILE="${CMAKE_CURRENT_SOURCE_DIR}/../../deploy/qos/fjm_fastdds_profiles.xml")
# The tier and dds: the directory's LABELS (gtest_discover_tests keeps only the first label
# of a list).
set_property(DIRECTORY PROPERTY LABELS service dds)
gtest_discover_tests(test_transport DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS transport)
