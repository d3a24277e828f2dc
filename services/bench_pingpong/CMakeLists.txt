# fjm-bench-pingpong: raw Fast DDS round trip of the lockstep payload (ControlCommand out,
# PlantState back) between two processes.
find_package(CLI11 REQUIRED)

add_executable(fjm-bench-pingpong main.cpp)
target_link_libraries(fjm-bench-pingpong PRIVATE fjm_transport CLI11::CLI11)
