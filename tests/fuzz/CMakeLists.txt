# libFuzzer targets, built with -DFJM_BUILD_FUZZ=ON by clang only; the top-level
# CMakeLists.txt then instruments every library (-fsanitize=fuzzer-no-link,address,undefined).
# tests/fuzz/run_fuzz.sh configures, builds and runs them.
#
#   fuzz_scenario         YAML text -> fjm::parse_scenario (then the canonical dump and re-parse)
#   fuzz_store            arbitrary bytes as a history file -> fjm::LearningStore (read-only and
#                         read-write on a copy) and a few reads
#   fuzz_memory_node      a sequence of CDR samples -> MemoryNode::handle(...)
#   fuzz_controller_node  a sequence of CDR samples -> ControllerNode::on_state/on_reply/
#                         on_restore/on_committed
#   fuzz_plant_node       a sequence of CDR samples -> PlantNode::on_trial/on_command
#   fjm_fuzz_seeds        writes the sample-sequence seed corpora (a real in-process run)
find_package(spdlog REQUIRED)

set(FJM_FUZZ_DEFS FJM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

function(fjm_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${FJM_FUZZ_DEFS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

fjm_fuzz_target(fuzz_scenario fjm_scenario_io fjm_core)
fjm_fuzz_target(fuzz_store fjm_store fjm_scenario_io fjm_core)
if(FJM_BUILD_SERVICES)
  fjm_fuzz_target(fuzz_memory_node fjm_nodes fjm_scenario_io spdlog::spdlog)
  fjm_fuzz_target(fuzz_controller_node fjm_nodes fjm_scenario_io spdlog::spdlog)
  fjm_fuzz_target(fuzz_plant_node fjm_nodes fjm_scenario_io spdlog::spdlog)
  add_executable(fjm_fuzz_seeds fjm_fuzz_seeds.cpp)
  target_link_libraries(fjm_fuzz_seeds PRIVATE fjm_nodes fjm_scenario_io spdlog::spdlog)
  target_include_directories(fjm_fuzz_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(fjm_fuzz_seeds PRIVATE ${FJM_FUZZ_DEFS})
  add_custom_target(fjm_fuzz_all DEPENDS fuzz_scenario fuzz_store fuzz_memory_node
                    fuzz_controller_node fuzz_plant_node fjm_fuzz_seeds)
else()
  add_custom_target(fjm_fuzz_all DEPENDS fuzz_scenario fuzz_store)
endif()

# Replays (ctest --test-dir <fuzz build>/tests/fuzz): every committed seed and every committed
# crash reproducer (tests/fuzz/crashes/<target>/) once; a reproducer that still crashes fails.
# Reproducers named strict-* are replayed with FJM_FUZZ_STRICT=1 (the extra oracles).
enable_testing()
set(FJM_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(FJM_FUZZ_CRASHES ${CMAKE_CURRENT_SOURCE_DIR}/crashes)
foreach(what scenario store memory_node controller_node plant_node)
  set(target fuzz_${what})
  if(NOT TARGET ${target})
    continue()
  endif()
  add_test(NAME fuzz.${what}.corpus COMMAND ${target} -runs=0 ${FJM_FUZZ_CORPUS}/${what})
  set_tests_properties(fuzz.${what}.corpus PROPERTIES LABELS "fuzz;slow" TIMEOUT 300)
  file(GLOB reproducers CONFIGURE_DEPENDS ${FJM_FUZZ_CRASHES}/${target}/*)
  foreach(file ${reproducers})
    get_filename_component(name ${file} NAME)
    add_test(NAME fuzz.${what}.crash.${name} COMMAND ${target} -runs=1 -timeout=10 ${file})
    set_tests_properties(fuzz.${what}.crash.${name} PROPERTIES LABELS "fuzz;slow" TIMEOUT 300)
    if(name MATCHES "^strict-")  # needs the strict oracles to fail
      set_tests_properties(fuzz.${what}.crash.${name} PROPERTIES ENVIRONMENT FJM_FUZZ_STRICT=1)
    endif()
  endforeach()
endforeach()
