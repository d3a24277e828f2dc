add_executable(fjm-controller main.cpp)
target_link_libraries(fjm-controller PRIVATE fjm_app fjm_protocol fjm_scenario_io Threads::Threads)
install(TARGETS fjm-controller RUNTIME DESTINATION bin)
