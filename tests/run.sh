#!/usr/bin/env bash
# The test command: installs what the chosen tier needs, builds, runs the tests with ctest.
#
#   bash tests/run.sh            the default suite: every test but the slow tier (ctest -LE slow:
#                                the unit and service tiers); installs the build's packages only
#   bash tests/run.sh --quick    build, then the unit tier only (ctest -L unit: no DDS, no service
#                                process, seconds each): the check before each commit
#   bash tests/run.sh --full     everything, as CI (.ci/run): every tier (the slow one too: soak,
#                                container, network namespaces, iceoryx shared memory, the
#                                security attack run), then the build without DDS and its tests,
#                                the fuzz targets, the ASan + UBSan build and its tests; installs
#                                what those need (podman, clang-14, iceoryx, ...)
#   bash tests/run.sh --help
#
# Extra arguments go to ctest after the tier's selection, so they narrow it:
#   bash tests/run.sh -L services          the service tests of the default suite
#   bash tests/run.sh --quick -R Golden    the golden tests
#   bash tests/run.sh --full -L soak       any tier (with arguments --full runs only this ctest
#                                          call, without the core, fuzz and sanitizer steps)
# Tier labels (tests/CMakeLists.txt): unit, service, slow; each test also carries its library's
# or tool's label (core, arm, scenario, store, cli, nodes, protocol, app, sim, history, sweep, memory,
# transport, services, monitor, security, soak, netns, container, bench, fuzz; tests.tiers: tests).
#
# The steps of --full after ctest: a build without DDS (-DFJM_BUILD_SERVICES=OFF, into
# ${FJM_CORE_BUILD_DIR:-build-core}) and its tests (fjm-sim, fjm-history and the libraries under
# them build and pass with no Fast DDS at all); the libFuzzer targets (clang-14, ASan + UBSan, in
# build-fuzz) replay the committed crash reproducers and explore for FJM_FUZZ_SECONDS (30) per
# target from the committed corpora, seeded (FJM_FUZZ_SEED, 1); last, an ASan + UBSan build (gcc,
# build-asan) runs the unit tests and the services' identity, resume, soak and recovery tests
# (tests/sanitize.sh --ci; FJM_SANITIZE=0 skips it).
# Every mode checks with ldd that fjm-sim, fjm-history and the node tests link no DDS library.
# Environment: FJM_BUILD_DIR (build), FJM_JOBS (2), FJM_TEST_DOMAIN_BASE (190: the first DDS
# domain id of the fixed-domain tests; another base lets two checkouts test on one host at once),
# FJM_CORE_BUILD_DIR, FJM_FUZZ_SECONDS, FJM_FUZZ_SEED, FJM_SANITIZE (--full).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=default
case ${1:-} in
  --quick) mode=quick; shift ;;
  --full) mode=full; shift ;;
  -h|--help) sed -n '2,34p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac
t_start=$(date +%s)
stamp() { echo "tests/run.sh: $1 after $(( $(date +%s) - t_start )) s"; }

if [ $mode = full ]; then
  # podman, buildah, runc, debootstrap, docker-compose: container tests; iproute2, nftables,
  # fastdds-tools (fast-discovery-server): the netns test; clang-14, libclang-rt-14-dev (libFuzzer,
  # sanitizer runtimes): the fuzz targets; iceoryx (iox-roudi): services.shared_memory.
  bash "$top/deploy/install-deps.sh" podman buildah runc debootstrap docker-compose iproute2 nftables \
    fastdds-tools clang-14 libclang-rt-14-dev iceoryx
else
  bash "$top/deploy/install-deps.sh"
fi
build_args=()
[ -z "${FJM_TEST_DOMAIN_BASE:-}" ] || build_args+=(-DFJM_TEST_DOMAIN_BASE="$FJM_TEST_DOMAIN_BASE")
bash "$top/deploy/build.sh" "${build_args[@]}"
stamp "build done"
build=${FJM_BUILD_DIR:-$top/build}

# no_dds EXE...: fails if one of the executables links a DDS library
no_dds() {
  local exe
  for exe in "$@"; do
    [ -x "$exe" ] || continue
    if ldd "$exe" | grep -Eq "libfastrtps|libddsc"; then
      echo "tests/run.sh: $exe links a DDS library" >&2
      exit 1
    fi
  done
}
no_dds "$build/services/sim/fjm-sim" "$build/services/history/fjm-history" "$build/tests/nodes/test_nodes"

cd "$build"
# Tests are parallel-safe: each picks its own DDS domain id and temporary directory.
ctest_run() { ctest --output-on-failure -j2 --timeout 900 "$@"; }
case $mode in
  quick) ctest_run -L unit "$@" ;;
  default) ctest_run -LE slow "$@" ;;
  full) ctest_run "$@" ;;
esac
stamp "ctest done"
if [ $mode != full ] || [ $# -gt 0 ]; then
  exit 0
fi

core_build=${FJM_CORE_BUILD_DIR:-$top/build-core}
echo "tests/run.sh: building without DDS (FJM_BUILD_SERVICES=OFF) in $core_build"
cmake -S "$top" -B "$core_build" -DCMAKE_BUILD_TYPE=Release -DFJM_BUILD_SERVICES=OFF \
  -DFJM_BUILD_BENCH=OFF >/dev/null
cmake --build "$core_build" -j"${FJM_JOBS:-2}"
no_dds "$core_build/services/sim/fjm-sim" "$core_build/services/history/fjm-history"
cd "$core_build"
ctest --output-on-failure -j2 --timeout 900 -LE slow
stamp "build without DDS and its tests done"
# Fuzz targets: the committed crash reproducers, then a bounded exploration per target from the
# committed corpora (FJM_FUZZ_SECONDS, default 30; seeded, FJM_FUZZ_SEED, so a CI failure can
# be replayed; FJM_FUZZ_SECONDS=0 only replays the corpora).
fuzz_seconds=${FJM_FUZZ_SECONDS:-30}
if [ "$fuzz_seconds" = 0 ]; then
  echo "tests/run.sh: fuzz targets: replaying the committed corpora and crash reproducers"
  FJM_FUZZ_REPLAY=1 bash "$top/tests/fuzz/run_fuzz.sh"
else
  echo "tests/run.sh: fuzz targets: committed reproducers, then $fuzz_seconds s of exploration per target"
  FJM_FUZZ_SEED=${FJM_FUZZ_SEED:-1} bash "$top/tests/fuzz/run_fuzz.sh" "$fuzz_seconds"
fi
stamp "fuzz done"
# ASan + UBSan (gcc, build-asan; tests/sanitize.sh --ci): the unit tests and the services'
# identity, resume, soak and recovery tests with every library and service sanitized; a
# sanitizer report fails the run. On by default (FJM_SANITIZE=0 skips it).
if [ "${FJM_SANITIZE:-1}" != 0 ]; then
  echo "tests/run.sh: ASan + UBSan build and tests (tests/sanitize.sh --ci; FJM_SANITIZE=0 skips them)"
  bash "$top/tests/sanitize.sh" --ci
  stamp "sanitizers done"
fi
