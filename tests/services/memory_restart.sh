#!/usr/bin/env bash
# SIGKILL the memory between iterations and restart it: no committed iteration is lost,
# PRAGMA integrity_check is ok, the controller waits and carries on.
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id mem
start controller "$CONTROLLER" --scenario "$SHORT" --run-id mem --json --commit-timeout 1000
wait_log "$T/controller.log" "iteration 0 committed"
kill -9 "$PID_memory"
note "memory killed after iteration 0 was committed"
[ "$(sql "$T/h.db" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check after the kill"
[ "$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations WHERE run_id = 'mem'")" -ge 1 ] || fail "iteration 0 lost"
sleep 2
wait_log "$T/controller.log" "has not committed iteration 1" 10
start memory2 "$MEMORY" --db "$T/h.db"
wait "$PID_controller" || fail "controller exit $?"
grep '^{' "$T/controller.log" >"$T/ctl.jsonl"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || fail "JSON lines differ from fjm-sim"
[ "$(sql "$T/h.db" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check at the end"
its=$(sql "$T/h.db" "SELECT GROUP_CONCAT(iteration) FROM (SELECT iteration FROM iterations WHERE run_id = 'mem' ORDER BY iteration)")
[ "$its" = "0,1,2" ] || fail "stored iterations: $its"
# Every iteration has its whole trace (ticks 0, 10, ..., 5000), also the one
# the controller sent again to the restarted memory.
! grep -q abort_tick "$T/sim.jsonl" || fail "the scenario aborts a trial: 501 trace rows expected of none"
rows=$(sql "$T/h.db" "SELECT GROUP_CONCAT(n) FROM (SELECT iteration, COUNT(*) AS n FROM traces WHERE run_id = 'mem' GROUP BY iteration ORDER BY iteration)")
[ "$rows" = "501,501,501" ] || fail "trace rows per iteration: $rows (501 each expected)"
note "trace rows per iteration: $rows"
echo "ok: memory killed and restarted; iterations $its stored with $rows trace rows, integrity ok, JSON lines == fjm-sim"
