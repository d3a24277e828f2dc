# fjm-history: reads the learning memory's SQLite file (read-only) and lists runs, prints the
# per-iteration figures, exports learning/trace samples as CSV and draws the paper's figures
# with gnuplot. No DDS.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)

add_executable(fjm-history src/main.cpp src/history.cpp src/plot.cpp)
target_include_directories(fjm-history PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# SQLite3 directly: only for sqlite3_config(SQLITE_CONFIG_URI) (read-only fallback, see history.cpp).
target_link_libraries(fjm-history PRIVATE
  fjm_store fjm_core fjm_scenario_io CLI11::CLI11 nlohmann_json::nlohmann_json SQLite::SQLite3)
install(TARGETS fjm-history RUNTIME DESTINATION bin)
