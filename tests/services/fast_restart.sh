#!/usr/bin/env bash
# SIGKILL the plant mid-trial and restart it, then SIGKILL the memory mid-trial and restart it,
# with the controller's --plant-timeout and --commit-timeout at 60 s: the run finishes only
# because the controller restarts the trial once the new plant matched (0.3 s after) and sends
# the trace and the iteration to the new memory once it matched (0.5 s after). JSON lines equal
# fjm-sim's, every iteration has its 501 trace rows, integrity_check ok.
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id fast
start controller "$CONTROLLER" --scenario "$SHORT" --run-id fast --json \
  --plant-timeout 60000 --commit-timeout 60000
t0=${EPOCHREALTIME%.*}

# Iteration 1 has begun: its first command was applied, so the trial is running.
wait_log "$T/plant.log" "iteration 1 (attempt [0-9a-f]*): first command applied" 60
kill -9 "$PID_plant"
note "plant killed in iteration 1"
start plant2 "$PLANT" --scenario "$SHORT" --run-id fast
wait_log "$T/controller.log" "a plant matched during iteration 1" 15
note "$(grep -o 'a plant matched during iteration 1.*' "$T/controller.log" | head -1)"

wait_log "$T/plant2.log" "iteration 2 (attempt [0-9a-f]*): first command applied" 30
kill -9 "$PID_memory"
note "memory killed in iteration 2"
start memory2 "$MEMORY" --db "$T/h.db"
wait_log "$T/controller.log" "a learning memory matched .* iteration 2's trial" 15
note "$(grep -o 'a learning memory matched .*' "$T/controller.log" | head -1)"

wait "$PID_controller" || fail "controller exit $?"
secs=$(( ${EPOCHREALTIME%.*} - t0 ))
grep '^{' "$T/controller.log" >"$T/ctl.jsonl"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || fail "JSON lines differ from fjm-sim"
! grep -q "has not committed iteration" "$T/controller.log" || fail "a commit waited out the commit timeout"
! grep -q "no plant state for" "$T/controller.log" || fail "a trial waited out the plant timeout"
[ "$(sql "$T/h.db" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check"
rows=$(sql "$T/h.db" "SELECT GROUP_CONCAT(n) FROM (SELECT iteration, COUNT(*) AS n FROM traces WHERE run_id = 'fast' GROUP BY iteration ORDER BY iteration)")
[ "$rows" = "501,501,501" ] || fail "trace rows per iteration: $rows (501 each expected)"
echo "ok: plant and memory restarted mid-trial; run done in about $secs s with 60 s timeouts; trace rows $rows; JSON lines == fjm-sim"
