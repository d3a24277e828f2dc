# fjm_nodes: the service logic as library classes fed by events (PlantNode, ControllerNode,
# MemoryNode), the port they talk through (port.hpp), its test double (testing.hpp) and the one
# sample filter. Wire types and conversions (fjm_protocol, fjm_idl_types), the store (fjm_store),
# no DDS entity and no libfastrtps: the unit tests drive the nodes with no DDS and no process.
find_package(spdlog REQUIRED)
file(GLOB FJM_NODES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fjm_nodes STATIC ${FJM_NODES_SOURCES})
target_include_directories(fjm_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_nodes PUBLIC fjm_protocol fjm_store fjm_scenario_io fjm_core fjm_cli spdlog::spdlog)
