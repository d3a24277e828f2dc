#!/usr/bin/env bash
# Cost of DDS-Security (not a test: prints JSON lines, asserts nothing).
#   bash tests/bench/bench_security.sh [BUILD_DIR]
# One paper M1 iteration (30 001 lockstep ticks, dt = 0.2 ms) per configuration, all in this one
# run, each with a fresh memory, plant and controller on loopback:
#   plain    no security;
#   secured  make-pki.sh's default governance (RTPS messages signed; commands, state, learning
#            and resume topics: submessage and payload encrypted; monitoring topics signed);
#   light    make-pki.sh --rtps-protection NONE --payload-protection NONE (submessages of those
#            topics still encrypted and authenticated);
# then plain again (drift of the machine). Prints wall time and us per tick of each, and the
# ratio of each secured configuration to the mean of the two plain runs.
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
bash "$top/deploy/security/make-pki.sh" "$T/secured" >/dev/null
bash "$top/deploy/security/make-pki.sh" "$T/light" --rtps-protection NONE --payload-protection NONE >/dev/null

one() {  # NAME SECURITY-DIR-or-none
  local name=$1 sec=$2 rc=0
  rm -f "$T/$name.db"*
  FJM_SECURITY=$sec "$bin/memory/fjm-memory" --db "$T/$name.db" >"$T/$name-memory.log" 2>&1 & pids+=($!)
  local m=$!
  FJM_SECURITY=$sec "$bin/plant/fjm-plant" --scenario "$scen" --run-id bench >"$T/$name-plant.log" 2>&1 & pids+=($!)
  local p=$!
  local t0 t1
  t0=$(date +%s.%N)
  FJM_SECURITY=$sec "$bin/controller/fjm-controller" --scenario "$scen" --run-id bench --iterations 1 \
    --json >"$T/$name.jsonl" 2>"$T/$name-controller.log" || rc=$?
  t1=$(date +%s.%N)
  kill -TERM $m $p; wait $m $p 2>/dev/null || true
  [ $rc = 0 ] || { tail -3 "$T/$name-controller.log" >&2; echo "{\"bench\": \"security\", \"config\": \"$name\", \"error\": $rc}"; return; }
  python3 - "$T/$name.db" "$name" "$t0" "$t1" <<'PY'
import json, sqlite3, sys
db, name, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
c = sqlite3.connect(db)
wall, = c.execute("SELECT wall_time_s FROM iterations WHERE run_id='bench' AND iteration=0").fetchone()
n = c.execute("SELECT n_ticks FROM runs WHERE run_id='bench'").fetchone()[0] + 1
print(json.dumps({"bench": "security_lockstep", "config": name, "ticks": n,
                  "iteration_wall_s": round(wall, 3), "us_per_tick": round(wall / n * 1e6, 1),
                  "controller_process_s": round(t1 - t0, 2)}))
PY
}
{
  one plain none
  one secured "$T/secured"
  one light "$T/light"
  one plain2 none
} | tee "$T/all.jsonl"
cmp -s "$T/plain.jsonl" "$T/secured.jsonl" && cmp -s "$T/plain.jsonl" "$T/light.jsonl" && same=true || same=false
python3 - "$T/all.jsonl" "$same" <<'PY'
import json, sys
rows = {r["config"]: r for r in map(json.loads, open(sys.argv[1])) if "us_per_tick" in r}
base = (rows["plain"]["us_per_tick"] + rows["plain2"]["us_per_tick"]) / 2
print(json.dumps({"bench": "security_ratio", "plain_us_per_tick": round(base, 1),
                  "secured_over_plain": round(rows["secured"]["us_per_tick"] / base, 2) if "secured" in rows else None,
                  "light_over_plain": round(rows["light"]["us_per_tick"] / base, 2) if "light" in rows else None,
                  "json_identical": sys.argv[2] == "true"}))
PY
