add_executable(fjm-plant main.cpp)
target_link_libraries(fjm-plant PRIVATE fjm_app fjm_protocol fjm_scenario_io Threads::Threads)
install(TARGETS fjm-plant RUNTIME DESTINATION bin)
