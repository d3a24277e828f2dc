add_executable(fjm-sim main.cpp)
target_link_libraries(fjm-sim PRIVATE fjm_core fjm_scenario_io CLI11::CLI11)
install(TARGETS fjm-sim RUNTIME DESTINATION bin)
