# fjm_store: the learning history's SQLite file (SQLiteCpp; no DDS), used by fjm-memory,
# fjm-sim --db and fjm-history; and RunRecorder, an in-process run recorded in it (fjm-sim --db).
find_package(SQLiteCpp REQUIRED)
add_library(fjm_store STATIC src/store.cpp src/run_recorder.cpp)
target_include_directories(fjm_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_store PUBLIC fjm_core PRIVATE fjm_scenario_io SQLiteCpp)
target_compile_features(fjm_store PUBLIC cxx_std_17)
# runs.created_by = "fjm-ailc <version>"
target_compile_definitions(fjm_store PRIVATE FJM_VERSION="${PROJECT_VERSION}")
