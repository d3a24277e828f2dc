#!/usr/bin/env bash
# ASan + UBSan build of the default suite and its ctest run (issue 10), without the container
# and network-namespace tests (they need root / podman, and run the Release binaries).
#
#   bash tests/sanitize.sh [ctest arguments]     e.g. bash tests/sanitize.sh -L nodes
#   bash tests/sanitize.sh --core [ctest args]   the DDS-free build (-DFJM_BUILD_SERVICES=OFF:
#        core, scenario, store, sim, history and their tests, in build-asan-core): the CI step
#   env: FJM_SAN_BUILD_DIR (default build-asan), FJM_SAN_CC / FJM_SAN_CXX (default gcc / g++),
#        FJM_JOBS (default 2), FJM_SAN_TARGETS (build only these targets, e.g. the unit tests
#        "test_core test_scenario test_protocol test_store test_nodes"; then pass the matching
#        ctest arguments, e.g. -L "core|scenario|protocol|nodes|memory" -LE dds)
#
# Every library and test is built with -fsanitize=address,undefined -fno-sanitize-recover=undefined
# (RelWithDebInfo, no -ffast-math, no -march=native: the numbers are those of the Release build,
# so the golden and bit-identity tests keep their meaning). A sanitizer report makes the test
# fail (halt_on_error; UBSan aborts). LeakSanitizer is on.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
services=ON
default_build=$top/build-asan
if [ "${1:-}" = --core ]; then
  shift
  services=OFF
  default_build=$top/build-asan-core
fi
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
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" "${launcher[@]}" >/dev/null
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
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:new_delete_type_mismatch=0:detect_stack_use_after_return=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
cd "$build"
set +e
if [ $# -eq 0 ]; then
  ctest --output-on-failure -j"$jobs" --timeout 1800 -LE "container|netns"
else
  ctest --output-on-failure -j"$jobs" --timeout 1800 "$@"
fi
rc=$?
set -e
t2=$(date +%s)
echo "tests/sanitize.sh: ctest $((t2 - t1)) s (exit $rc)"
exit $rc
