# fjm_cli: the top of every program (no DDS): the exit-code table, command-line parsing with
# those codes, the catch-all that turns any exception into one line and a code, and running
# gnuplot (fjm/cli/gnuplot.hpp: fjm-history plot, fjm-sweep --plot).
find_package(CLI11 REQUIRED)
add_library(fjm_cli STATIC src/cli.cpp src/gnuplot.cpp)
target_include_directories(fjm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_cli PUBLIC CLI11::CLI11)
