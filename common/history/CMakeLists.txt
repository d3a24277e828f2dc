# fjm_history: what fjm-history does (open a learning history read-only, look up runs and
# iterations, CSV export, the paper's figures with gnuplot). No DDS.
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(fjm_history STATIC src/history.cpp src/commands.cpp src/plot.cpp)
target_include_directories(fjm_history PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# SQLite3 directly: only for sqlite3_config(SQLITE_CONFIG_URI) (read-only fallback, see history.cpp).
target_link_libraries(fjm_history PUBLIC fjm_store fjm_core fjm_cli PRIVATE fjm_scenario_io nlohmann_json::nlohmann_json SQLite::SQLite3)
