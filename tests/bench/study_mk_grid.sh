#!/usr/bin/env bash
# The M x K grid study of deploy/docs/benchmarks.md "Model error: the M x K grid": each SCENARIO
# on a 9 x 9 grid of plant M and plant K within +-20 % (the nominal model in the controller),
# against the paper's law run with the exact model (model = plant) on the same plants; 10
# iterations, the sensor model of paper_m1_kc0.07_sensors.yaml (20-bit angles, velocity noise
# 1e-4 rad/s). Prints one markdown row per scenario: on the plants where the exact-model law has
# no abort from k = 1 on, how many the scenario holds from k = 1 on, how many abort at k = 0, and
# J(9) / the exact-model law's J(9), median and max. One case at a time (--jobs 1, JOBS=N to
# change); about 10 s per scenario (and as much for the exact-model law) on the 2-core VM.
#   bash tests/bench/study_mk_grid.sh [SCENARIO ...]     (default deploy/scenarios/recommended_m1.yaml)
#   BUILD=DIR ITER=N JOBS=N KEEP=DIR bash tests/bench/study_mk_grid.sh ...
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
[ $# -gt 0 ] || set -- "$top/deploy/scenarios/recommended_m1.yaml"
build=${BUILD:-$top/build}
iters=${ITER:-10}
jobs=${JOBS:-1}
SWEEP=$build/services/sweep/fjm-sweep
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
meas='  measurement: {angle_resolution: 5.992112452678286e-06, noise_std: [0.0, 1.0e-4, 0.0, 1.0e-4], seed: 1}'
with_sensors() { awk -v m="$meas" '{print} /^  initial_state:/{print m}' "$1"; }
V="-20%:+20%:9"
with_sensors "$top/deploy/scenarios/paper_m1_kc0.07.yaml" >"$T/exact.yaml"
"$SWEEP" "$T/exact.yaml" --vary plant.M,model.M=$V --vary plant.K,model.K=$V --iterations "$iters" \
  --jobs "$jobs" -q --csv "$T/exact.csv" >/dev/null
i=0
for s in "$@"; do
  with_sensors "$s" >"$T/s$i.yaml"
  grep -q '^  measurement:' "$T/s$i.yaml" || { echo "$s: no 'initial_state:' line to add the sensors after" >&2; exit 2; }
  "$SWEEP" "$T/s$i.yaml" --vary plant.M=$V --vary plant.K=$V --iterations "$iters" --jobs "$jobs" -q \
    --csv "$T/s$i.csv" >/dev/null
  echo "$(basename "$s")" >"$T/s$i.name"
  i=$((i + 1))
done
[ -z "${KEEP:-}" ] || { mkdir -p "$KEEP"; cp "$T"/*.csv "$T"/*.name "$KEEP"/; }
cd "$T" && python3 "$top/tests/bench/study_mk_grid_table.py" "$i" "$iters"
