#!/usr/bin/env bash
# The model-error study of deploy/docs/benchmarks.md "Model error": SCENARIO (default
# deploy/scenarios/robust_m1.yaml) against the paper's law run with the exact model, 10 iterations,
# 20-bit angles and velocity noise 1e-4 rad/s, on each of M, K, I, L, J off by +-2.5, 5, 10, 20%
# one at a time and 50 random plants within +-15% (seed 9). Prints the per-plant table (markdown)
# and the counts. About 20 s on 2 cores.
#   bash tests/bench/study_model_error.sh [SCENARIO] [BUILD_DIR]
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
scen=${1:-$top/deploy/scenarios/robust_m1.yaml}
build=${2:-$top/build}
SWEEP=$build/services/sweep/fjm-sweep
SIM=$build/services/sim/fjm-sim
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
meas='  measurement: {angle_resolution: 5.992112452678286e-06, noise_std: [0.0, 1.0e-4, 0.0, 1.0e-4], seed: 1}'
awk -v m="$meas" '{print} /^  initial_state:/{print m}' "$scen" >"$T/rob.yaml"
awk -v m="$meas" '{print} /^  initial_state:/{print m}' "$top/deploy/scenarios/paper_m1_kc0.07.yaml" >"$T/exact.yaml"
V="-20%,-10%,-5%,-2.5%,+2.5%,+5%,+10%,+20%"
SP="plant.M,plant.K,plant.I,plant.L,plant.J=15%"
for k in M K I L J; do
  "$SWEEP" "$T/rob.yaml" --vary plant.$k=$V --iterations 10 -q --csv "$T/rob_$k.csv" >/dev/null
  "$SWEEP" "$T/exact.yaml" --vary plant.$k,model.$k=$V --iterations 10 -q --csv "$T/ex_$k.csv" >/dev/null
done
"$SWEEP" "$T/rob.yaml" --random 50 --spread "$SP" --seed 9 --iterations 10 -q --csv "$T/rob_rand.csv" >/dev/null
# The exact-model law on the same random plants: the cases' scenarios with their model section
# removed (the model then defaults to the plant's).
"$SWEEP" "$T/exact.yaml" --random 50 --spread "$SP" --seed 9 --iterations 1 -q \
  --write-scenarios "$T/exsc" >/dev/null
mkdir -p "$T/exj"
for f in "$T"/exsc/case_*.yaml; do
  b=$(basename "$f" .yaml)
  sed -i -e '/^model:/,/^reference:/{/^reference:/!d}' -e 's/^  iterations: .*/  iterations: 10/' "$f"
  "$SIM" "$f" --json -q >"$T/exj/$b.jsonl"
done
cd "$T" && python3 "$top/tests/bench/study_model_error_table.py"
