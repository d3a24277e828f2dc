# Service tests: real processes over DDS on this host. Each test has its own domain id
# (fjm_test_domain, tests/CMakeLists.txt).
find_program(SQLITE3 sqlite3 REQUIRED)
set(FJM_SERVICE_TESTS lockstep_identity resume_after_kill memory_restart scenario_mismatch foreign_run
    run_id_mismatch implausible_state multi_robot)
# fjm_service_test(NAME SCRIPT [SCENARIO]): tests/services/SCRIPT.sh as services.NAME, on its own
# domain; SCENARIO replaces the short scenario the script runs (FJM_TEST_SCENARIO, lib.sh).
function(fjm_service_test name script)
  fjm_test_domain(domain)
  set(env "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${domain}")
  if(ARGC GREATER 2)
    set(env "${env};FJM_TEST_SCENARIO=${ARGV2}")
  endif()
  add_test(NAME services.${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh)
  set_tests_properties(services.${name} PROPERTIES LABELS "services;dds" TIMEOUT 300 ENVIRONMENT "${env}")
endfunction()
foreach(t ${FJM_SERVICE_TESTS})
  fjm_service_test(${t} ${t})
endforeach()
# The identity and resume tests again with plant.measurement on (20-bit angles, velocity noise:
# the plant service measures, the controller steps on the measured state), and with every
# lasting-learning option on (README "Options beyond the paper"; iteration 0 aborts, so
# on_abort: last_completed resumes from zero), and with a wrong nominal model and
# controller.model_adaptation on (the identifier's state is stored and restored with the learning),
# and with all of these at once (short_m1_T1_all.yaml).
foreach(t lockstep_identity resume_after_kill)
  fjm_service_test(${t}_sensors ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_sensors.yaml)
  fjm_service_test(${t}_options ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_options.yaml)
  fjm_service_test(${t}_adapt ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_adapt.yaml)
  fjm_service_test(${t}_all ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_all.yaml)
endforeach()
