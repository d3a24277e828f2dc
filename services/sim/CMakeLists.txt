# fjm-sim: the in-process run (fjm_core), optionally recorded in a learning history (fjm_store).
# No DDS: builds with FJM_BUILD_SERVICES=OFF.
add_executable(fjm-sim main.cpp)
target_link_libraries(fjm-sim PRIVATE fjm_core fjm_scenario_io fjm_store fjm_cli CLI11::CLI11)
install(TARGETS fjm-sim RUNTIME DESTINATION bin)

# Start-up: a whole paper run is a few tens of ms, and the dynamic loader took ~2 ms of
# it (3 500 relocations against libstdc++, yaml-cpp and SQLite). Where the static archives exist
# (Debian's -dev packages ship them) fjm-sim links those and the C++ runtime statically; libc and
# libm stay shared, so the in-process and the distributed runs call the same libm.
option(FJM_SIM_STATIC_DEPS "Link fjm-sim's C++ runtime, yaml-cpp and SQLite statically" ON)
if(FJM_SIM_STATIC_DEPS AND NOT FJM_BUILD_FUZZ)
  find_library(FJM_YAML_CPP_ARCHIVE NAMES libyaml-cpp.a)
  find_library(FJM_SQLITE3_ARCHIVE NAMES libsqlite3.a)
  if(FJM_YAML_CPP_ARCHIVE AND FJM_SQLITE3_ARCHIVE)
    find_package(SQLiteCpp REQUIRED)
    find_package(Threads REQUIRED)
    # The archives before the shared libraries the targets bring (SQLiteCpp before the SQLite
    # it calls); --as-needed then drops the shared ones.
    target_link_libraries(fjm-sim PRIVATE ${FJM_YAML_CPP_ARCHIVE} SQLiteCpp ${FJM_SQLITE3_ARCHIVE}
                                          ${CMAKE_DL_LIBS} Threads::Threads m)
    target_link_options(fjm-sim PRIVATE -static-libstdc++ -static-libgcc LINKER:-O1,--as-needed)
  else()
    message(STATUS "fjm-sim: no libyaml-cpp.a / libsqlite3.a: linked against the shared libraries")
  endif()
endif()
