# fjm-history: reads the learning memory's SQLite file (read-only) and lists runs, prints the
# per-iteration figures, exports learning/trace samples as CSV and draws the paper's figures
# with gnuplot. No DDS: builds with FJM_BUILD_SERVICES=OFF.
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
add_executable(fjm-history main.cpp)
target_link_libraries(fjm-history PRIVATE
  fjm_history fjm_store fjm_core fjm_cli CLI11::CLI11 SQLite::SQLite3)
install(TARGETS fjm-history RUNTIME DESTINATION bin)
