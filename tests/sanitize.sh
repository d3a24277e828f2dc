#!/usr/bin/env bash
# ASan + UBSan build of the default suite and its ctest run, without the container
# and network-namespace tests (they need root / podman, and run the Release binaries).
#
#   bash tests/sanitize.sh [ctest arguments]     e.g. bash tests/sanitize.sh -L nodes
#   bash tests/sanitize.sh --core [ctest args]   the DDS-free build (-DFJM_BUILD_SERVICES=OFF:
#        core, scenario, store, sim, history and their tests, in build-asan-core)
#   bash tests/sanitize.sh --ci     the CI step (tests/run.sh): only the targets of the unit tests
#        (test_core test_scenario test_protocol test_store test_nodes) and the services
#        (fjm-sim fjm-memory fjm-plant fjm-controller fjm-history), then the unit tests
#        (labels core, scenario, protocol, nodes, store without dds) and the service tests
#        services.lockstep_identity, services.resume_after_kill, services.fast_restart, soak.short,
#        soak.controller_recovery
#   env: FJM_SAN_BUILD_DIR (default build-asan), FJM_SAN_CC / FJM_SAN_CXX (default gcc / g++),
#        FJM_JOBS (default 2), FJM_SAN_TARGETS (build only these targets, e.g. the unit tests
#        "test_core test_scenario test_protocol test_store test_nodes"; then pass the matching
#        ctest arguments, e.g. -L "core|scenario|protocol|nodes|store" -LE dds),
#        FJM_SAN_OPT (optimisation flags; --ci: "-O1 -g1", else RelWithDebInfo's -O2 -g)
#
# fjm-sim links its C++ runtime shared here (FJM_SIM_STATIC_DEPS=OFF): a static libstdc++'s own
# operator new would hide the allocations from ASan.
# Every library and test is built with -fsanitize=address,undefined -fno-sanitize-recover=undefined
# (RelWithDebInfo, no -ffast-math, no -march=native: the numbers are those of the Release build,
# so the golden and bit-identity tests keep their meaning). A sanitizer report makes the test
# fail (halt_on_error; UBSan aborts). LeakSanitizer is on.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
services=ON
default_build=$top/build-asan
ci=0
if [ "${1:-}" = --core ]; then
  shift
  services=OFF
  default_build=$top/build-asan-core
elif [ "${1:-}" = --ci ]; then
  shift
  ci=1
  FJM_SAN_TARGETS=${FJM_SAN_TARGETS:-"test_core test_scenario test_protocol test_store test_nodes fjm-sim fjm-memory fjm-plant fjm-controller fjm-history"}
  # -O1 -g1 (line tables only): the usual ASan set-up, and the cheapest build that still gives
  # file:line stack traces. Measured on controller_node.cpp: 29 s of CPU against 69 s with
  # RelWithDebInfo's -O2 -g (Release -O3: 13 s). The numbers do not change with the optimisation
  # level (-ffp-contract=off, no -ffast-math, SSE2: every operation is IEEE in the source order).
  FJM_SAN_OPT=${FJM_SAN_OPT:-"-O1 -g1"}
fi
opt=()
[ -n "${FJM_SAN_OPT:-}" ] && opt=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$FJM_SAN_OPT -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$FJM_SAN_OPT -DNDEBUG")
build=${FJM_SAN_BUILD_DIR:-$default_build}
jobs=${FJM_JOBS:-2}
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
t0=$(date +%s)
CC=${FJM_SAN_CC:-gcc} CXX=${FJM_SAN_CXX:-g++} cmake -S "$top" -B "$build" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFJM_BUILD_BENCH=OFF -DFJM_BUILD_SERVICES=$services \
  -DFJM_SIM_STATIC_DEPS=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" "${opt[@]}" "${launcher[@]}" >/dev/null
if [ -n "${FJM_SAN_TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build "$build" -j"$jobs" --target $FJM_SAN_TARGETS
else
  cmake --build "$build" -j"$jobs"
fi
t1=$(date +%s)
echo "tests/sanitize.sh: build $((t1 - t0)) s"
# new_delete_type_mismatch=0: Debian's libfastrtps 2.9 itself deletes an RTPSWriter member with the
# wrong size (RTPSWriter::~RTPSWriter, 88 vs 56 bytes), in every test that deletes a DataWriter.
# ASan has no suppression entry for this check (its suppressions file covers interceptors and
# ODR only), so the check is off as a whole; every other ASan check stays on. The suppression
# files (tests/sanitizers/*.supp) hold the reports of third-party code, one comment per entry.
supp=$top/tests/sanitizers
# Every report also goes into a file (log_path, one per process): a service the test stops with
# SIGTERM (the plant, the memory) can report at its exit (LeakSanitizer) without the test seeing
# its exit code; such files fail the run below.
reports=$build/sanitizer-reports
rm -rf "$reports"
mkdir -p "$reports"
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:new_delete_type_mismatch=0:detect_stack_use_after_return=0:log_path=$reports/asan}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp:log_path=$reports/ubsan}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$supp/lsan.supp:print_suppressions=0}
cd "$build"
set +e
if [ $ci = 1 ]; then
  # The unit tests (no DDS), then the service tests of the scope (one ctest call each: ctest
  # cannot select "labels L or names R" in one).
  ctest --output-on-failure -j"$jobs" --timeout 1800 -L "core|scenario|protocol|nodes|store" -LE dds
  rc=$?
  ctest --output-on-failure -j"$jobs" --timeout 1800 \
    -R '^(services\.lockstep_identity|services\.resume_after_kill|services\.fast_restart|soak\.short|soak\.controller_recovery)$'
  rc2=$?
  [ $rc = 0 ] && rc=$rc2
elif [ $# -eq 0 ]; then
  ctest --output-on-failure -j"$jobs" --timeout 1800 -LE "container|netns"
  rc=$?
else
  ctest --output-on-failure -j"$jobs" --timeout 1800 "$@"
  rc=$?
fi
set -e
t2=$(date +%s)
# A file with an error report (ASan/LSan "ERROR:", UBSan "runtime error:") fails the run; a file
# with warnings only (e.g. ASan's note on __asan_handle_no_return) is printed.
if compgen -G "$reports/*" >/dev/null; then
  for f in "$reports"/*; do
    if grep -Eq "ERROR: (Address|Leak|UndefinedBehavior)Sanitizer|runtime error:" "$f"; then
      echo "tests/sanitize.sh: sanitizer report (the test may have passed without seeing it): $f"
      [ $rc = 0 ] && rc=1
    else
      echo "tests/sanitize.sh: sanitizer warnings only: $f"
    fi
    head -60 "$f"
  done
fi
echo "tests/sanitize.sh: ctest $((t2 - t1)) s (exit $rc)"
exit $rc
