# Service tests: real processes over DDS on this host. Each test has its own domain id
# (fjm_test_domain, tests/CMakeLists.txt).
find_program(SQLITE3 sqlite3 REQUIRED)
set(FJM_SERVICE_TESTS lockstep_identity resume_after_kill memory_restart fast_restart scenario_mismatch
    foreign_run run_id_mismatch implausible_state multi_robot realtime_trial)
# fjm_service_test(NAME SCRIPT [SCENARIO]): tests/services/SCRIPT.sh as services.NAME, on its own
# domain; SCENARIO replaces the short scenario the script runs (FJM_TEST_SCENARIO, lib.sh).
# fjm_service_test_env(NAME SCRIPT SCENARIO ENV...): the same with a scenario ("" for the
# script's own) and more environment (e.g. FJM_DDS=cyclonedds: every service on Cyclone DDS).
function(fjm_service_test_env name script scenario)
  fjm_test_domain(domain)
  set(env "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${domain}")
  if(scenario)
    set(env "${env};FJM_TEST_SCENARIO=${scenario}")
  endif()
  foreach(e ${ARGN})
    set(env "${env};${e}")
  endforeach()
  add_test(NAME services.${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}.sh)
  set_tests_properties(services.${name} PROPERTIES LABELS "services;dds;service" TIMEOUT 300 ENVIRONMENT "${env}")
endfunction()
function(fjm_service_test name script)
  fjm_service_test_env(${name} ${script} "${ARGV2}")
endfunction()
foreach(t ${FJM_SERVICE_TESTS})
  fjm_service_test(${t} ${t})
endforeach()
# The identity and resume tests again with plant.measurement on (20-bit angles, velocity noise:
# the plant service measures, the controller steps on the measured state), and with every
# lasting-learning option on (deploy/docs/learning.md; iteration 0 aborts, so
# on_abort: last_completed resumes from zero), and with a wrong nominal model and
# controller.model_adaptation on (the identifier's state is stored and restored with the learning),
# and with all of these at once (short_m1_T1_all.yaml).
foreach(t lockstep_identity resume_after_kill)
  fjm_service_test(${t}_sensors ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_sensors.yaml)
  fjm_service_test(${t}_options ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_options.yaml)
  fjm_service_test(${t}_adapt ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_adapt.yaml)
  fjm_service_test(${t}_all ${t} ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_all.yaml)
endforeach()
# Cyclone DDS (--dds cyclonedds, FJM_DDS): the identity and the resume after SIGKILL with every
# service on Cyclone, and the mixed-vendor runs (plant on one vendor, controller on the other,
# memory on either: mixed_vendor.sh). A Cyclone iteration of the short scenario takes ~0.35 s:
# the kill comes 20 ms after the start of iteration 1 instead of 100 ms.
if(TARGET fjm_transport_cyclone)
  fjm_service_test_env(lockstep_identity_cyclone lockstep_identity "" FJM_DDS=cyclonedds)
  fjm_service_test_env(lockstep_identity_cyclone_all lockstep_identity
                       ${CMAKE_CURRENT_SOURCE_DIR}/short_m1_T1_all.yaml FJM_DDS=cyclonedds)
  fjm_service_test_env(resume_after_kill_cyclone resume_after_kill "" FJM_DDS=cyclonedds
                       FJM_TEST_KILL_DELAY=0.02)
  fjm_service_test_env(fast_restart_cyclone fast_restart "" FJM_DDS=cyclonedds)
  # Shared memory (deploy/cyclonedds_shm.xml, iceoryx's RouDi in a namespace of the test's own):
  # the resume after SIGKILL with the per-tick pair over iceoryx; skipped (77) without root.
  # Tier slow, like netns: it needs root, a mount + network namespace and the iceoryx package,
  # which only bash tests/run.sh --full installs.
  fjm_service_test_env(shared_memory shared_memory "")
  set_tests_properties(services.shared_memory PROPERTIES SKIP_RETURN_CODE 77
                       LABELS "services;dds;slow")
  fjm_service_test_env(mixed_vendor mixed_vendor "")
  fjm_service_test_env(dds_flag dds_flag "")
  fjm_service_test_env(realtime_trial_cyclone realtime_trial "" FJM_DDS=cyclonedds)
endif()
