#!/usr/bin/env bash
# Cost of DDS-Security (not a test: prints JSON lines, asserts nothing).
#   bash tests/bench/bench_security.sh [BUILD_DIR]
# One paper M1 iteration (30 001 lockstep ticks, dt = 0.2 ms) per configuration, all in this one
# run, each with a fresh memory, plant and controller on loopback:
#   plain    no security;
#   then each governance of FJM_BENCH_CONFIGS (default below: "NAME=make-pki.sh options", ";"
#   between configurations), e.g.
#   secured  make-pki.sh's default governance;
#   light    --rtps-protection NONE --payload-protection NONE (submessages encrypted, payload not);
#   payload  --rtps-protection NONE --metadata-protection NONE (payload encrypted, submessages
#            and RTPS messages not protected; monitoring payload signed);
#   ...
# then plain again (drift of the machine). Prints wall time and us per tick of each (and the CPU
# time of plant + controller per tick), and the ratios of each secured configuration to the mean
# of the two plain runs.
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
configs=${FJM_BENCH_CONFIGS:-"secured=;light=--rtps-protection NONE --payload-protection NONE;payload_msign=--rtps-protection NONE --metadata-protection SIGN;payload=--rtps-protection NONE --metadata-protection NONE;auth_only=--rtps-protection NONE --metadata-protection NONE --payload-protection NONE"}
names=()
IFS=';' read -ra specs <<<"$configs"
for spec in "${specs[@]}"; do
  name=${spec%%=*}
  # shellcheck disable=SC2086
  bash "$top/deploy/security/make-pki.sh" "$T/$name" ${spec#*=} >/dev/null
  names+=("$name")
done

one() {  # NAME SECURITY-DIR-or-none
  local name=$1 sec=$2 rc=0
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
  [ $rc = 0 ] || { tail -3 "$T/$name-controller.log" >&2; echo "{\"bench\": \"security\", \"config\": \"$name\", \"error\": $rc}"; return; }
  python3 - "$T/$name.db" "$name" "$t0" "$t1" "$plant_cpu" "$ctl_cpu" <<'PY'
import json, sqlite3, sys
db, name, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
cpu = float(sys.argv[5]) + float(sys.argv[6])
c = sqlite3.connect(db)
wall, = c.execute("SELECT wall_time_s FROM iterations WHERE run_id='bench' AND iteration=0").fetchone()
n = c.execute("SELECT n_ticks FROM runs WHERE run_id='bench'").fetchone()[0] + 1
print(json.dumps({"bench": "security_lockstep", "config": name, "ticks": n,
                  "iteration_wall_s": round(wall, 3), "us_per_tick": round(wall / n * 1e6, 1),
                  "controller_process_s": round(t1 - t0, 2),
                  "cpu_us_per_tick": round(cpu / n * 1e6, 1)}))
PY
}
{
  one plain none
  for name in "${names[@]}"; do one "$name" "$T/$name"; done
  one plain2 none
} | tee "$T/all.jsonl"
same=true
for name in "${names[@]}"; do cmp -s "$T/plain.jsonl" "$T/$name.jsonl" || same=false; done
python3 - "$T/all.jsonl" "$same" <<'PY'
import json, sys
rows = {r["config"]: r for r in map(json.loads, open(sys.argv[1])) if "us_per_tick" in r}
base = (rows["plain"]["us_per_tick"] + rows["plain2"]["us_per_tick"]) / 2
cbase = (rows["plain"]["cpu_us_per_tick"] + rows["plain2"]["cpu_us_per_tick"]) / 2
out = {"bench": "security_ratio", "plain_us_per_tick": round(base, 1),
       "plain_cpu_us_per_tick": round(cbase, 1)}
for name, r in rows.items():
    if not name.startswith("plain"):
        out[name + "_over_plain"] = round(r["us_per_tick"] / base, 2)
        out[name + "_cpu_over_plain"] = round(r["cpu_us_per_tick"] / cbase, 2)
out["json_identical"] = sys.argv[2] == "true"
print(json.dumps(out))
PY
