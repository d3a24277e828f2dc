# fjm-sweep: robustness and tuning studies (grid or Monte Carlo over any scenario key), each case
# run in process as fjm-sim runs it, in parallel. No DDS: builds with FJM_BUILD_SERVICES=OFF.
add_executable(fjm-sweep main.cpp)
target_link_libraries(fjm-sweep PRIVATE fjm_sweep fjm_scenario_io fjm_core fjm_cli CLI11::CLI11)
install(TARGETS fjm-sweep RUNTIME DESTINATION bin)
