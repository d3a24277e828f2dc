# fjm-monitor: reads the tracking error and the iteration summaries with Eclipse Cyclone DDS
# (C API, types from idlc), the proof that another vendor's application reads the fjm topics.
# Configured only when Cyclone DDS is installed (idl/ then defines fjm_idl_cyclone).
# find_package again: imported targets (CycloneDDS::ddsc) are visible only in the directory that
# found them (idl/), and fjm_idl_cyclone's PUBLIC link to it resolves here.
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)

# fjm_monitor: the reading and printing (monitor.hpp), unit-tested in tests/monitor; the
# program is its command line.
add_library(fjm_monitor STATIC monitor.cpp)
target_include_directories(fjm_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fjm_monitor PUBLIC fjm_idl_cyclone CycloneDDS::ddsc PRIVATE fjm_cli fjm_core fjm_security)
add_executable(fjm-monitor main.cpp)
target_link_libraries(fjm-monitor PRIVATE fjm_monitor fjm_cli CLI11::CLI11)
# Cyclone's DDS-Security plugins (Debian: in a directory of their own, not on the loader's path);
# empty: by name only. The environment variable FJM_CYCLONE_SECURITY_DIR overrides it at run time.
find_library(FJM_CYCLONE_SECURITY_AUTH dds_security_auth
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/x86_64-linux-gnu/libddsc0debian)
if(FJM_CYCLONE_SECURITY_AUTH)
  get_filename_component(FJM_CYCLONE_SECURITY_DIR ${FJM_CYCLONE_SECURITY_AUTH} DIRECTORY)
else()
  set(FJM_CYCLONE_SECURITY_DIR "")
endif()
target_compile_definitions(fjm_monitor PRIVATE FJM_CYCLONE_SECURITY_DIR="${FJM_CYCLONE_SECURITY_DIR}")
install(TARGETS fjm-monitor RUNTIME DESTINATION bin)
# Cyclone config for one host (all traffic on 127.0.0.1): CYCLONEDDS_URI=file://<this file>
install(FILES ${PROJECT_SOURCE_DIR}/deploy/cyclonedds_loopback.xml DESTINATION share/fjm-ailc/qos)
