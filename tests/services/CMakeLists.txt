# Service tests: real processes over DDS on this host. Each test has its own domain id.
find_program(SQLITE3 sqlite3 REQUIRED)
set(FJM_SERVICE_TESTS lockstep_identity resume_after_kill memory_restart scenario_mismatch foreign_run
    run_id_mismatch implausible_state)
# Domains FJM_TEST_DOMAIN_BASE + 0..9 (200..209 by default). The others: memory service tests 20..59, monitor 60..99, transport
# 100..199 (from their pid), history base + 30: tests running in parallel never share a domain.
set(domain ${FJM_TEST_DOMAIN_BASE})
foreach(t ${FJM_SERVICE_TESTS})
  add_test(NAME services.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(services.${t} PROPERTIES
    LABELS "services;dds"
    TIMEOUT 300
    ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${domain}")
  math(EXPR domain "${domain} + 1")
endforeach()
# The same two tests on a scenario with every lasting-learning option on (README "Options beyond
# the paper"; iteration 0 aborts, so on_abort: last_completed resumes from zero).
foreach(t lockstep_identity resume_after_kill)
  add_test(NAME services.${t}_options COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(services.${t}_options PROPERTIES
    LABELS "services;dds"
    TIMEOUT 300
    ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${domain};FJM_SCENARIO=${CMAKE_CURRENT_SOURCE_DIR}/short_m1_options.yaml")
  math(EXPR domain "${domain} + 1")
endforeach()
