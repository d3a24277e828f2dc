# fjm-memory: the learning-memory service: fjm::nodes::MemoryNode (fjm_nodes) wired to DDS.
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
add_executable(fjm-memory main.cpp)
target_link_libraries(fjm-memory PRIVATE fjm_app fjm_nodes fjm_store fjm_transport spdlog::spdlog CLI11::CLI11)
install(TARGETS fjm-memory RUNTIME DESTINATION bin)
