# Soak (tests/soak/soak.sh): random SIGKILLs and SIGSTOPs of every service during 10-iteration
# runs. The default suite runs the short version (2 rounds, about 1-2 minutes, label soak); a long
# one by hand: FJM_SOAK_ROUNDS=30 bash tests/soak/soak.sh. Each test on its own fixed domain (fjm_test_domain).
find_program(SQLITE3 sqlite3 REQUIRED)
fjm_test_domain(soak_domain)
add_test(NAME soak.short COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/soak.sh)
set_tests_properties(soak.short PROPERTIES
  LABELS "soak;dds;slow"
  TIMEOUT 600
  ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${soak_domain}")

# Recovery after a controller SIGKILL (kill -> the restarted controller's first command applied by
# the plant), bounded relative to the same run's median trial time (controller_recovery.sh).
fjm_test_domain(recovery_domain)
add_test(NAME soak.controller_recovery COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/controller_recovery.sh)
set_tests_properties(soak.controller_recovery PROPERTIES
  LABELS "soak;dds;slow"
  TIMEOUT 300
  ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${recovery_domain}")

# fjm-flood writes junk samples to the topics of one service; flood_rss.sh floods all three
# during a run and checks that their RSS stays below 64 MB and the run's history is unchanged.
add_executable(fjm-flood fjm_flood.cpp)
target_link_libraries(fjm-flood PRIVATE fjm_transport fjm_idl_fastdds)
fjm_test_domain(flood_domain)
add_test(NAME soak.flood_rss COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flood_rss.sh)
set_tests_properties(soak.flood_rss PROPERTIES
  LABELS "soak;dds;slow"
  TIMEOUT 300
  ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${flood_domain};FJM_FLOOD=$<TARGET_FILE:fjm-flood>")
