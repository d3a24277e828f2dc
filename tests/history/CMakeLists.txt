# fjm-history against a database made by a real distributed run (three processes over DDS on
# this host, its own fixed domain: fjm_test_domain): JSON identity, CSV export, figures, bad databases, read-only.
find_program(SQLITE3 sqlite3 REQUIRED)
fjm_test_domain(history_domain)
add_test(NAME history.distributed_db COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/history_db.sh)
set_tests_properties(history.distributed_db PROPERTIES
  LABELS "history;dds;service"
  TIMEOUT 300
  ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=${history_domain};FJM_HISTORY=$<TARGET_FILE:fjm-history>")
