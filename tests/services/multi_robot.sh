#!/usr/bin/env bash
# Three robots on one domain with one memory: three plant + controller pairs with their own run
# ids and three different short scenarios (the short paper M1; the same with plant.measurement;
# kc = 0.09 and another initial state), all started at once and sharing one fjm-memory (one
# SQLite file). No cross-talk: every pair's JSON lines equal fjm-sim's for its own scenario (the
# three differ, so a sample of another pair taken for its own would show), the history holds the
# three runs, each with all its iterations and samples under its own scenario, and every plant
# counts the other runs' samples it ignored.
source "$(dirname "$0")/lib.sh"
# stop NAME PATTERN: SIGTERM, the final log line PATTERN, then the exit (0) within 10 s; a process
# still there after its final line is killed with a warning (Fast DDS 2.9.1 deadlocked once in a
# participant's teardown under heavy load; that is not what this test checks).
stop() {
  local pid=PID_$1 i=0
  kill -TERM "${!pid}"
  wait_log "$T/$1.log" "$2" 15
  while kill -0 "${!pid}" 2>/dev/null && [ $i -lt 1000 ]; do sleep 0.01; i=$((i + 1)); done
  if kill -0 "${!pid}" 2>/dev/null; then
    echo "WARNING: $1 did not exit within 10 s of its final log line: killed"
    kill -9 "${!pid}"
  else
    wait "${!pid}" || fail "$1 exit $?"
  fi
}
sed -e 's/kc: 0.07/kc: 0.09/' -e 's/initial_state: \[0.5, /initial_state: [0.51, /' "$SHORT" >"$T/c.yaml"
grep -q "kc: 0.09" "$T/c.yaml" && grep -q "initial_state: \[0.51, " "$T/c.yaml" || fail "c.yaml not derived"
declare -A SCEN=([ra]="$SHORT" [rb]="$FJM_SRC/tests/services/short_m1_T1_sensors.yaml" [rc]="$T/c.yaml")
RUNS=(ra rb rc)
for r in "${RUNS[@]}"; do "$SIM" "${SCEN[$r]}" --json -q >"$T/sim_$r.jsonl"; done
! cmp -s "$T/sim_ra.jsonl" "$T/sim_rb.jsonl" && ! cmp -s "$T/sim_ra.jsonl" "$T/sim_rc.jsonl" &&
  ! cmp -s "$T/sim_rb.jsonl" "$T/sim_rc.jsonl" || fail "the three scenarios give the same JSON"

start memory "$MEMORY" --db "$T/h.db"
for r in "${RUNS[@]}"; do start "plant_$r" "$PLANT" --scenario "${SCEN[$r]}" --run-id "$r"; done
for r in "${RUNS[@]}"; do
  "$CONTROLLER" --scenario "${SCEN[$r]}" --run-id "$r" --json >"$T/ctl_$r.jsonl" 2>"$T/controller_$r.log" &
  PIDS+=($!)  # killed on exit when the test fails
  printf -v "CPID_$r" '%s' $!
done
# The default profile's 1 MiB socket buffers are applied: every socket of a plant on this
# domain's ports receives into 2 x 1 MiB (Linux doubles it; capped by net.core.rmem_max). The
# 208 KiB default overflowed with 4 robots (tests/bench/bench_scale.sh: ~10^5 drops, restarts).
if command -v ss >/dev/null; then
  wait_log "$T/plant_ra.log" "plant ready"
  want=$((2 * 1048576)); max=$((2 * $(cat /proc/sys/net/core/rmem_max)))
  [ "$max" -lt "$want" ] && want=$max
  base=$((7400 + 250 * FJM_DOMAIN))
  got=$(ss -u -a -m -p -n | awk -v pid="pid=$PID_plant_ra," -v lo=$base -v hi=$((base + 249)) -v want=$want '
    index($0, pid) { n_ = split($4, a, ":"); port = a[n_] + 0; mine = port >= lo && port <= hi; getline
                     if (mine) { match($0, /rb[0-9]+/); rb = substr($0, RSTART + 2, RLENGTH - 2) + 0
                                 n++; if (rb < want) bad++ } }
    END { print n + 0, bad + 0 }')
  [ "${got% *}" -ge 2 ] && [ "${got#* }" -eq 0 ] ||
    { ss -u -a -m -p -n | grep -A1 "pid=$PID_plant_ra,"; fail "plant sockets (count, below $want bytes): $got"; }
fi
for r in "${RUNS[@]}"; do
  p=CPID_$r
  wait "${!p}" || fail "controller $r exit $?"
done
for r in "${RUNS[@]}"; do
  cmp "$T/sim_$r.jsonl" "$T/ctl_$r.jsonl" ||
    { diff "$T/sim_$r.jsonl" "$T/ctl_$r.jsonl" | head; fail "run $r: JSON lines differ from fjm-sim"; }
  [ "$(wc -l <"$T/ctl_$r.jsonl")" -eq 3 ] || fail "run $r: expected 3 iterations"
done

# The history: three runs, each with iterations 0..2, 3 x 5001 learning samples, and its own
# scenario (the stored name; rc's stored kc).
got=$(sql "$T/h.db" "SELECT run_id || ':' || COUNT(*) || ':' || MIN(iteration) || ':' || MAX(iteration)
                     FROM iterations GROUP BY run_id ORDER BY run_id" | tr '\n' ' ')
[ "$got" = "ra:3:0:2 rb:3:0:2 rc:3:0:2 " ] || fail "iterations per run: $got"
for r in "${RUNS[@]}"; do
  n=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning WHERE run_id = '$r'")
  [ "$n" -eq $((3 * 5001)) ] || fail "run $r: $n learning rows"
done
[ "$(sql "$T/h.db" "SELECT scenario_name FROM runs WHERE run_id = 'rb'")" = short-m1-T1-sensors ] ||
  fail "run rb: stored scenario name"
# (the canonical text writes 17 digits: 0.09 is 0.089999999999999997)
sql "$T/h.db" "SELECT scenario_yaml FROM runs WHERE run_id = 'rc'" >"$T/rc_stored.yaml"
grep -q "kc: 0.0899999" "$T/rc_stored.yaml" && grep -q "initial_state: \[0.5100000" "$T/rc_stored.yaml" ||
  fail "run rc: stored scenario is not its own"
sql "$T/h.db" "SELECT scenario_yaml FROM runs WHERE run_id = 'ra'" | grep -q "initial_state: \[0.5, " ||
  fail "run ra: stored scenario is not its own"
[ "$(sql "$T/h.db" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check"
"$FJM_BIN/history/fjm-history" --db "$T/h.db" runs >"$T/runs.txt" 2>&1 || fail "fjm-history runs"
for r in "${RUNS[@]}"; do
  grep -qE "^$r +M1 .* 3/3 " "$T/runs.txt" || { cat "$T/runs.txt"; fail "fjm-history: run $r not listed with 3/3 iterations"; }
done

# The plants' final lines count the other runs' samples they ignored (commands and trial
# commands of the two other controllers: thousands each).
for r in "${RUNS[@]}"; do
  stop "plant_$r" "plant stops"
  line=$(grep -o "plant stops; ignored samples: [0-9]* of other runs" "$T/plant_$r.log") ||
    fail "plant $r: no final count of foreign samples"
  foreign=$(echo "$line" | grep -o "[0-9]* of other" | cut -d' ' -f1)
  [ "$foreign" -ge 5000 ] || fail "plant $r ignored only $foreign samples of other runs"
  echo "plant $r: $foreign samples of other runs ignored"
  grep -o "ignored plant states: [0-9]* of other runs" "$T/controller_$r.log" || fail "controller $r: no count"
done
stop memory "closed "
grep -q "totals: 9 iterations committed" "$T/memory.log" || fail "memory: not 9 commits"
! grep -q "dropped because the worker's queue was full" "$T/memory.log" || fail "memory dropped samples"
echo "ok: 3 robots on one domain and one memory: 3 x JSON == fjm-sim, 3 runs x 3 iterations stored"
