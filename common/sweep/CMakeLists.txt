# fjm_sweep: fjm-sweep's library (robustness and tuning studies): scenario keys by path over the
# canonical dump, grid / Monte Carlo cases, the parallel in-process runner (fjm::Simulator), the
# CSV, summary table and gnuplot figure. No DDS, no SQLite.
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)
add_library(fjm_sweep STATIC src/sweep.cpp src/sweep_output.cpp)
target_include_directories(fjm_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_sweep PUBLIC fjm_core fjm_cli PRIVATE fjm_scenario_io yaml-cpp Threads::Threads)
