# fjm_cli: the top of every program (no DDS): the exit-code table, command-line parsing with
# those codes, and the catch-all that turns any exception into one line and a code.
find_package(CLI11 REQUIRED)
add_library(fjm_cli STATIC src/cli.cpp)
target_include_directories(fjm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_cli PUBLIC CLI11::CLI11)
