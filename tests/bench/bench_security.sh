#!/usr/bin/env bash
# Cost of DDS-Security (not a test: prints JSON lines, asserts nothing).
#   bash tests/bench/bench_security.sh [BUILD_DIR]
# One paper M1 iteration (30 001 lockstep ticks, dt = 0.2 ms) per configuration, all in this one
# run, each with a fresh memory, plant and controller on loopback:
#   plain    no security;
#   then each governance of FJM_BENCH_CONFIGS ("NAME=make-pki.sh options", ";" between
#   configurations; the options are spelt out, so a NAME means the same whatever the default):
#   hardened  --rtps-protection SIGN --metadata-protection ENCRYPT --payload-protection ENCRYPT
#             (make-pki.sh's default until 2026-12-19)
#   light     --rtps-protection NONE --metadata-protection ENCRYPT --payload-protection NONE
#   payload_msign  --rtps-protection NONE --metadata-protection SIGN --payload-protection ENCRYPT
#   payload   --rtps-protection NONE --metadata-protection NONE --payload-protection ENCRYPT
#             (make-pki.sh's default: payload encrypted, monitoring payload signed)
#   auth_only everything NONE (authentication and access control only: not the requirement)
# FJM_BENCH_ROUNDS times (default 1) in turn, then plain once more (drift of the machine). Prints
# wall time and us per tick of each run (and the CPU time of plant + controller per tick), and the
# ratio of each configuration's median to the median of the plain runs (the wall-time ratio is
# the goal's measure; on a loaded machine interleaved rounds and medians keep it comparable).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$top/build}
bin=$build/services
export FJM_DOMAIN=${FJM_DOMAIN:-$((20 + $$ % 60))}
export FJM_QOS_PROFILE=$top/deploy/qos/fjm_fastdds_profiles.xml
T=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$T"; }
trap cleanup EXIT
scen=${FJM_BENCH_SCENARIO:-$top/deploy/scenarios/paper_m1_kc0.07.yaml}
k="--rtps-protection"; m="--metadata-protection"; p="--payload-protection"
configs=${FJM_BENCH_CONFIGS:-"hardened=$k SIGN $m ENCRYPT $p ENCRYPT;light=$k NONE $m ENCRYPT $p NONE;payload_msign=$k NONE $m SIGN $p ENCRYPT;payload=$k NONE $m NONE $p ENCRYPT;auth_only=$k NONE $m NONE $p NONE"}
names=()
IFS=';' read -ra specs <<<"$configs"
for spec in "${specs[@]}"; do
  name=${spec%%=*}
  # shellcheck disable=SC2086
  bash "$top/deploy/security/make-pki.sh" "$T/$name" ${spec#*=} >/dev/null
  names+=("$name")
done

one() {  # NAME SECURITY-DIR-or-none ROUND
  local config=$1 sec=$2 round=$3 rc=0
  local name=$config-r$round
  rm -f "$T/$name.db"*
  FJM_SECURITY=$sec "$bin/memory/fjm-memory" --db "$T/$name.db" >"$T/$name-memory.log" 2>&1 & pids+=($!)
  local m=$!
  FJM_SECURITY=$sec "$bin/plant/fjm-plant" --scenario "$scen" --run-id bench >"$T/$name-plant.log" 2>&1 & pids+=($!)
  local p=$!
  local t0 t1
  t0=$(date +%s.%N)
  FJM_SECURITY=$sec /usr/bin/time -f "%U %S" -o "$T/$name-controller.cpu" \
    "$bin/controller/fjm-controller" --scenario "$scen" --run-id bench --iterations 1 \
    --json >"$T/$name.jsonl" 2>"$T/$name-controller.log" || rc=$?
  t1=$(date +%s.%N)
  # CPU seconds (user + system) of the plant and the controller: on a loaded machine the wall
  # time mostly measures the scheduler, the CPU time what the work costs
  local tck plant_cpu ctl_cpu
  tck=$(getconf CLK_TCK)
  plant_cpu=$(awk -v t="$tck" '{ print ($14 + $15) / t }' "/proc/$p/stat")
  ctl_cpu=$(awk '{ print $1 + $2 }' "$T/$name-controller.cpu")
  kill -TERM $m $p; wait $m $p 2>/dev/null || true
  [ $rc = 0 ] || { tail -3 "$T/$name-controller.log" >&2; echo "{\"bench\": \"security\", \"config\": \"$config\", \"round\": $round, \"error\": $rc}"; return; }
  python3 "$top/tests/bench/bench_security_row.py" "$T/$name.db" "$config" "$t0" "$t1" "$plant_cpu" "$ctl_cpu" "$round"
}
rounds=${FJM_BENCH_ROUNDS:-1}
{
  for r in $(seq 1 "$rounds"); do
    one plain none "$r"
    for name in "${names[@]}"; do one "$name" "$T/$name" "$r"; done
  done
  one plain none $((rounds + 1))  # the drift of the machine over the whole series
} | tee "$T/all.jsonl"
same=true
for f in "$T"/*-r*.jsonl; do cmp -s "$T/plain-r1.jsonl" "$f" || same=false; done
python3 "$top/tests/bench/bench_security_ratio.py" "$T/all.jsonl" "$same"
