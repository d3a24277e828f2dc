#!/usr/bin/env bash
# The test command: installs what it needs, builds, runs the whole suite with ctest.
#   bash tests/run.sh                         # everything (about 10 min cold, 1 min warm)
#   bash tests/run.sh -LE "container|netns"   # extra arguments go to ctest: here without the
#                                             # podman image test and the network-namespace test
#   bash tests/run.sh -L core                 # only the numerical core
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# podman, buildah, runc, debootstrap, docker-compose: container tests; iproute2, nftables,
# fastdds-tools (fast-discovery-server): the netns test.
bash "$top/deploy/install-deps.sh" podman buildah runc debootstrap docker-compose iproute2 nftables fastdds-tools
bash "$top/deploy/build.sh"
build=${FJM_BUILD_DIR:-$top/build}
cd "$build"
# Tests are parallel-safe: each picks its own DDS domain id and temporary directory.
ctest --output-on-failure -j2 --timeout 900 "$@"
