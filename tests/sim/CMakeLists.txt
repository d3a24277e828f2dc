# fjm-sim's command-line tests: no DDS (also registered with FJM_BUILD_SERVICES=OFF), a few
# seconds each (tier unit): fjm-sim --db recorded into a learning history and read back by
# fjm-history, the schema-version-1 fixture, bad input, traces, resume, libm variants.
find_program(SQLITE3 sqlite3 REQUIRED)
add_test(NAME history.sim_db COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/history_sim_db.sh)
set_tests_properties(history.sim_db PROPERTIES
  LABELS "sim;history;unit"
  TIMEOUT 300
  ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>;FJM_HISTORY=$<TARGET_FILE:fjm-history>")
# Bad scenarios and damaged files refused with the table's exit codes.
set(_bad_input_env "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>;FJM_HISTORY=$<TARGET_FILE:fjm-history>")
if(FJM_BUILD_SERVICES)
  list(APPEND _bad_input_env "FJM_MEMORY=${CMAKE_BINARY_DIR}/services/memory/fjm-memory")
endif()
add_test(NAME sim.bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh)
set_tests_properties(sim.bad_input PROPERTIES LABELS "sim;unit" TIMEOUT 300
                     ENVIRONMENT "${_bad_input_env}")
# plant.measurement: fjm-sim --trace's x1_true column, the true-state figures.
add_test(NAME sim.trace_sensors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/trace_sensors.sh)
set_tests_properties(sim.trace_sensors PROPERTIES LABELS "sim;unit" TIMEOUT 120
                     ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>")
# controller.on_abort: last_completed: fjm-sim --db resumed after aborted iterations.
add_test(NAME sim.on_abort_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/on_abort_resume.sh)
set_tests_properties(sim.on_abort_resume PROPERTIES LABELS "sim;unit" TIMEOUT 120
                     ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>")
# fjm/core/fastmath.hpp: results independent of glibc's CPU-selected libm variant.
add_test(NAME sim.libm_variants COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/libm_variants.sh)
set_tests_properties(sim.libm_variants PROPERTIES LABELS "sim;unit" TIMEOUT 300
                     ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>")
# controller.learning_mode: fjm-sim --learning-mode, the outputs' learning field, learn_until resumed.
add_test(NAME sim.learning_mode COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/learning_mode.sh)
set_tests_properties(sim.learning_mode PROPERTIES LABELS "sim;unit" TIMEOUT 120
                     ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_SIM=$<TARGET_FILE:fjm-sim>")
