# fjm_store: the learning memory's SQLite file (SQLiteCpp; no DDS), used by fjm-memory and the
# history tool. fjm-memory: the learning-memory service (DDS <-> fjm_store).
find_package(SQLiteCpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_library(fjm_store STATIC src/store.cpp)
target_include_directories(fjm_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_store PUBLIC fjm_core PRIVATE SQLiteCpp)
target_compile_features(fjm_store PUBLIC cxx_std_17)

# Common flags, logging, QoS profile lookup and signals come from fjm_app (services/app).
add_executable(fjm-memory src/main.cpp)
target_link_libraries(fjm-memory PRIVATE
  fjm_store fjm_protocol fjm_transport fjm_scenario_io fjm_app spdlog::spdlog CLI11::CLI11)
install(TARGETS fjm-memory RUNTIME DESTINATION bin)
