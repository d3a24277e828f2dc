# Distributed run across network namespaces (tests/netns/run_netns_test.sh): plant, controller
# and memory each in its own namespace, DDS over UDP on veth pairs to a bridge; multicast
# discovery, initial peers with multicast dropped, a 2 s link cut of the controller.
# Needs root and `ip netns` (exit 77: skipped). Serial: it is timing-sensitive (the link cut
# relies on the services' timeouts) and the namespaces are isolated, so its DDS domain (42)
# shares nothing with the tests on the host's loopback.
add_test(NAME netns.distributed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_netns_test.sh)
set_tests_properties(netns.distributed PROPERTIES
  LABELS "netns;slow"
  RUN_SERIAL TRUE
  TIMEOUT 600
  SKIP_RETURN_CODE 77
  ENVIRONMENT "FJM_BIN=${CMAKE_BINARY_DIR}/services;FJM_SRC=${CMAKE_SOURCE_DIR};FJM_TEST_DOMAIN=42")
