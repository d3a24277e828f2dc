#!/usr/bin/env bash
# The test command: installs what it needs, builds, runs the whole default suite with ctest.
#   bash tests/run.sh            # everything in the default suite
#   bash tests/run.sh -L core    # extra arguments go to ctest
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$top/deploy/install-deps.sh"
bash "$top/deploy/build.sh"
build=${FJM_BUILD_DIR:-$top/build}
cd "$build"
# Tests are parallel-safe: each picks its own DDS domain id and temporary directory.
ctest --output-on-failure -j2 --timeout 900 "$@"
