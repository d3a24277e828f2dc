# fjm_core: the numerical core. Pure C++17 + Eigen: no DDS, no SQLite, no logging, no file I/O.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(fjm_core STATIC
  src/scenario.cpp
  src/plant.cpp
  src/reference.cpp
  src/error_trajectory.cpp
  src/fuzzy.cpp
  src/learning_trajectory.cpp
  src/learning_mode.cpp
  src/laws.cpp
  src/q_filter.cpp
  src/controller.cpp
  src/identifier.cpp
  src/drift.cpp
  src/sensor.cpp
  src/simulator.cpp
  src/arm.cpp
  src/arm_controller.cpp
  src/arm_identifier.cpp
  src/report.cpp
)
# One file per control law (src/laws/<name>.cpp, listed once in src/laws.cpp): no edit here.
file(GLOB FJM_LAW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/laws/*.cpp)
target_sources(fjm_core PRIVATE ${FJM_LAW_SOURCES})
target_include_directories(fjm_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_core PUBLIC Eigen3::Eigen)
# -fno-math-errno: libm calls need not set errno (same results, fewer wrappers and barriers).
target_compile_options(fjm_core PRIVATE -fno-math-errno)

