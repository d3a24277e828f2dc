# DDS-Security tests: the start-up checks, a secured distributed run and resume, the
# attacks of fjm-probe refused, revoked and rotated-out identities refused by a live cell, a
# service stopping when its identity expires, fjm-monitor (Cyclone) reading a secured run as a viewer.
# fjm-probe is the attacker. Each test on its own fixed domain (fjm_test_domain).
find_program(SQLITE3 sqlite3 REQUIRED)
find_program(OPENSSL openssl REQUIRED)
find_package(CLI11 REQUIRED)
add_executable(fjm-probe fjm_probe.cpp)
target_link_libraries(fjm-probe PRIVATE fjm_transport fjm_security fjm_idl_fastdds CLI11::CLI11)

set(FJM_SECURITY_TESTS startup_errors attacks secured_runs handshake_stall revocation expiry
  duplicate_roles)
if(TARGET fjm-monitor)
  list(APPEND FJM_SECURITY_TESTS monitor_viewer)
endif()
foreach(t ${FJM_SECURITY_TESTS})
  fjm_test_domain(domain)
  add_test(NAME security.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh)
  set_tests_properties(security.${t} PROPERTIES
    LABELS "security;dds;service"
    TIMEOUT 300
    ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${domain};FJM_PROBE=$<TARGET_FILE:fjm-probe>")
endforeach()
# security.attacks bounds its secured run itself (150 s under attack, 60 s after the attackers
# stop: attacks.sh) and reports a stall; this is only the outer limit
# (over 3 minutes: the slow tier, not the default suite)
set_tests_properties(security.attacks PROPERTIES TIMEOUT 420 LABELS "security;dds;slow")
# security.revocation runs four cells one after the other (110-170 s on a loaded machine: slow)
set_tests_properties(security.revocation PROPERTIES TIMEOUT 420 LABELS "security;dds;slow")
