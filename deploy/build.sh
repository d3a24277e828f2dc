#!/usr/bin/env bash
# Configures and builds fjm-ailc (Release, -j2) into ${FJM_BUILD_DIR:-build}.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FJM_BUILD_DIR:-$top/build}
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"${FJM_JOBS:-2}"
