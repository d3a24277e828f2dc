#!/usr/bin/env bash
# The test command: installs what it needs, builds, runs the whole suite with ctest.
#   bash tests/run.sh                         # everything (about 30 min cold on 2 cores, builds included)
#   bash tests/run.sh -LE "container|netns"   # extra arguments go to ctest: here without the
#                                             # podman image test and the network-namespace test
#   bash tests/run.sh -L core                 # only the numerical core
# A full run (no arguments, as in CI) then builds again without DDS (-DFJM_BUILD_SERVICES=OFF,
# into ${FJM_CORE_BUILD_DIR:-build-core}) and runs that build's tests: fjm-sim, fjm-history and
# the libraries under them must build and pass with no Fast DDS at all. Then the libFuzzer targets
# (clang-14, ASan + UBSan, in build-fuzz) replay the committed crash reproducers and explore for
# FJM_FUZZ_SECONDS (30) per target from the committed corpora, seeded (FJM_FUZZ_SEED, 1). Last,
# an ASan + UBSan build (gcc, build-asan) runs the unit tests and the services' identity, resume,
# soak and recovery tests (tests/sanitize.sh --ci): about 12 min cold on 2 cores (10 min build,
# 2 min tests; measured quiet); FJM_SANITIZE=0 skips it.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# podman, buildah, runc, debootstrap, docker-compose: container tests; iproute2, nftables,
# fastdds-tools (fast-discovery-server): the netns test; clang-14, libclang-rt-14-dev (libFuzzer,
# sanitizer runtimes): the fuzz targets; iceoryx (iox-roudi): services.shared_memory.
bash "$top/deploy/install-deps.sh" podman buildah runc debootstrap docker-compose iproute2 nftables fastdds-tools \
  clang-14 libclang-rt-14-dev iceoryx
bash "$top/deploy/build.sh"
build=${FJM_BUILD_DIR:-$top/build}
cd "$build"
# Tests are parallel-safe: each picks its own DDS domain id and temporary directory.
ctest --output-on-failure -j2 --timeout 900 "$@"
if [ $# -eq 0 ]; then
  core_build=${FJM_CORE_BUILD_DIR:-$top/build-core}
  echo "tests/run.sh: building without DDS (FJM_BUILD_SERVICES=OFF) in $core_build"
  cmake -S "$top" -B "$core_build" -DCMAKE_BUILD_TYPE=Release -DFJM_BUILD_SERVICES=OFF \
    -DFJM_BUILD_BENCH=OFF >/dev/null
  cmake --build "$core_build" -j"${FJM_JOBS:-2}"
  # fjm-sim and fjm-history link no DDS library (in either build), nor do the node unit tests.
  for exe in "$core_build/services/sim/fjm-sim" "$core_build/services/history/fjm-history" \
             "$build/services/sim/fjm-sim" "$build/services/history/fjm-history" \
             "$build/tests/nodes/test_nodes"; do
    [ -x "$exe" ] || continue
    if ldd "$exe" | grep -Eq "libfastrtps|libddsc"; then
      echo "tests/run.sh: $exe links a DDS library" >&2
      exit 1
    fi
  done
  cd "$core_build"
  ctest --output-on-failure -j2 --timeout 900 -LE container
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
  # ASan + UBSan (gcc, build-asan; tests/sanitize.sh --ci): the unit tests and the services'
  # identity, resume, soak and recovery tests with every library and service sanitized; a
  # sanitizer report fails the run. On by default (FJM_SANITIZE=0 skips it).
  if [ "${FJM_SANITIZE:-1}" != 0 ]; then
    echo "tests/run.sh: ASan + UBSan build and tests (tests/sanitize.sh --ci; FJM_SANITIZE=0 skips them)"
    bash "$top/tests/sanitize.sh" --ci
  fi
fi
