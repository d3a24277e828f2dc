# fjm_scenario_io: YAML scenario files <-> fjm::Scenario (yaml-cpp), canonical dump and hash.
find_package(yaml-cpp REQUIRED)
add_library(fjm_scenario_io STATIC
  src/scenario_io.cpp
)
target_include_directories(fjm_scenario_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_scenario_io PUBLIC fjm_core PRIVATE yaml-cpp)
