# fjm-memory: the learning-memory service (DDS <-> fjm_store).
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
add_executable(fjm-memory main.cpp)
target_link_libraries(fjm-memory PRIVATE
  fjm_store fjm_protocol fjm_transport fjm_scenario_io fjm_app spdlog::spdlog CLI11::CLI11)
install(TARGETS fjm-memory RUNTIME DESTINATION bin)
