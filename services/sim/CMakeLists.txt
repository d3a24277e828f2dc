# fjm-sim: the in-process run (fjm_core), optionally recorded in a learning history (fjm_store).
# No DDS: builds with FJM_BUILD_SERVICES=OFF.
add_executable(fjm-sim main.cpp)
target_link_libraries(fjm-sim PRIVATE fjm_core fjm_scenario_io fjm_store fjm_cli CLI11::CLI11)
install(TARGETS fjm-sim RUNTIME DESTINATION bin)
