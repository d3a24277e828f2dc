find_package(GTest REQUIRED)
# Every test carries one tier label (tests/run.sh picks the tiers) besides its library's label:
#   unit     no DDS, no service process, seconds (GoogleTest suites, fjm-sim / fjm-sweep /
#            fjm-history command-line tests): ctest -L unit, bash tests/run.sh --quick
#   service  service processes or participants over DDS on this host
#   slow     soak, container, network namespaces, iceoryx shared memory, the security attack
#            run, fuzz replays (and, outside ctest, the sanitizer and fuzz steps of
#            bash tests/run.sh --full)
# bash tests/run.sh runs everything but slow; --full runs everything. The GoogleTest directories
# set their tier with the directory's LABELS property (gtest_discover_tests keeps only the first
# label of a list); tests.tiers checks that every test of the build has exactly one tier.
# The tests that run on a fixed DDS domain take the next free id with fjm_test_domain(VAR), from
# FJM_TEST_DOMAIN_BASE on (190, 191, ... in the order the tests are declared). Two checkouts can run
# their suites at once on one host with different bases (e.g. -DFJM_TEST_DOMAIN_BASE=140); the
# GoogleTest DDS tests claim a free id per process with a lock file (tests/common/test_domain.hpp:
# memory 20..59, transport 100..189), the monitor test takes 60 + pid % 40. Ids stop at 230
# (Fast DDS allows 232; Cyclone 0.10 refuses a governance naming 231).
set(FJM_TEST_DOMAIN_BASE 190 CACHE STRING "first DDS domain id of the fixed-domain tests")
set_property(GLOBAL PROPERTY FJM_NEXT_TEST_DOMAIN ${FJM_TEST_DOMAIN_BASE})
function(fjm_test_domain var)
  get_property(d GLOBAL PROPERTY FJM_NEXT_TEST_DOMAIN)
  if(d GREATER 230 OR d LESS 0)
    message(FATAL_ERROR "fixed-domain tests: id ${d} is out of 0..230 (FJM_TEST_DOMAIN_BASE ${FJM_TEST_DOMAIN_BASE})")
  endif()
  math(EXPR next "${d} + 1")
  set_property(GLOBAL PROPERTY FJM_NEXT_TEST_DOMAIN ${next})
  set(${var} ${d} PARENT_SCOPE)
endfunction()
include(GoogleTest)
add_subdirectory(core)
add_subdirectory(arm)
add_subdirectory(scenario)
add_subdirectory(store)
add_subdirectory(cli)
if(FJM_BUILD_SERVICES)
  add_subdirectory(transport)
  add_subdirectory(protocol)
  add_subdirectory(nodes)
  add_subdirectory(app)
  add_subdirectory(services)
  add_subdirectory(monitor)
  add_subdirectory(memory)
  add_subdirectory(history)
  add_subdirectory(netns)
  add_subdirectory(security)
  add_subdirectory(soak)
endif()
add_subdirectory(container)
add_subdirectory(sim)
add_subdirectory(sweep)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME tests.tiers COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_tiers.py
         ${CMAKE_BINARY_DIR} ${CMAKE_CTEST_COMMAND})
set_tests_properties(tests.tiers PROPERTIES LABELS "tests;unit" TIMEOUT 60)
