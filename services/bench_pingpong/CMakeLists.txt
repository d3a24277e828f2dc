# fjm-bench-pingpong: raw DDS round trip of the lockstep payload (ControlCommand out, PlantState
# back) between two processes, on Fast DDS, Cyclone DDS (when installed) or across the two.
find_package(CLI11 REQUIRED)

add_executable(fjm-bench-pingpong main.cpp)
target_link_libraries(fjm-bench-pingpong PRIVATE fjm_transport CLI11::CLI11)
if(TARGET fjm_transport_cyclone)
  target_link_libraries(fjm-bench-pingpong PRIVATE fjm_transport_cyclone)
  target_compile_definitions(fjm-bench-pingpong PRIVATE FJM_HAVE_CYCLONEDDS
    FJM_CYCLONE_CONFIG="${CMAKE_SOURCE_DIR}/deploy/cyclonedds_loopback.xml")
endif()
