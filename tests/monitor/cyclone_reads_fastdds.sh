#!/usr/bin/env bash
# fjm-monitor (Cyclone DDS, C API) reads what the Fast DDS services publish, all on 127.0.0.1:
# a monitor started before the services receives every tracking sample and the 3 summaries of
# the short scenario, equal (exactly) to the controller's JSON lines and to the memory's traces;
# a monitor started after iteration 0 still gets its summary (transient local across vendors).
here=$(cd "$(dirname "$0")" && pwd)
export FJM_TEST_DOMAIN=${FJM_TEST_DOMAIN:-$((60 + $$ % 40))}
# Fast DDS reachable by Cyclone over loopback unicast (see the comment in the file).
export FJM_QOS_PROFILE=${FJM_QOS_PROFILE:-$here/fastdds_loopback.xml}
source "$FJM_SRC/tests/services/lib.sh"
export CYCLONEDDS_URI=file://$FJM_SRC/deploy/cyclonedds_loopback.xml
MONITOR=$FJM_BIN/monitor/fjm-monitor
PY=${PYTHON3:-python3}
RUN=mon
note "domain $FJM_DOMAIN"

# 1. The monitor, before any service.
"$MONITOR" --csv --every 50 --iterations 3 --timeout 60 >"$T/mon.csv" 2>"$T/monitor.log" &
PIDS+=($!); PID_monitor=$!
wait_log "$T/monitor.log" "waiting for the controller" 10

# 2. The controller next: it creates its writers and waits for the memory, so the monitor can be
#    matched before the first sample is written (tracking_error is volatile: a reader matched
#    later misses what was written before).
"$CONTROLLER" --scenario "$SHORT" --run-id $RUN --json --memory-timeout 60000 \
  >"$T/ctl.jsonl" 2>"$T/controller.log" &
PIDS+=($!); PID_controller=$!
wait_log "$T/monitor.log" "fjm/tracking_error: 1 writer(s) matched" 30
wait_log "$T/monitor.log" "fjm/iteration_summary: 1 writer(s) matched" 30
sleep 0.5  # the Fast DDS side matches our readers at about the same time; a margin for it
note "monitor matched the controller's writers"

# 3. Memory and plant: the run starts.
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id $RUN

# 4. A late monitor (aligned table, this run only) once iteration 0 is summarised. The memory is
#    held (SIGSTOP) until the late monitor has matched the controller's writers: the controller
#    then waits at a commit instead of finishing the short run (about 1 s) first, which it did
#    once in CI on a loaded machine (the late monitor found no writer and gave up after 30 s).
wait_log "$T/mon.csv" "^summary,$RUN,0," 60
kill -STOP "$PID_memory"
"$MONITOR" --run-id $RUN --iterations 3 --timeout 30 >"$T/late.txt" 2>"$T/late.log" &
PIDS+=($!); PID_late=$!
wait_log "$T/late.log" "fjm/iteration_summary: 1 writer(s) matched" 30
kill -CONT "$PID_memory"

wait "$PID_controller" || fail "controller exit $?"
wait "$PID_monitor" || fail "monitor exit $?"
wait "$PID_late" || fail "late monitor exit $?"
kill -TERM "$PID_memory"; wait "$PID_memory" || true
note "$(tail -1 "$T/monitor.log")"

# 5. Checks. Every published tracking sample (every 10th tick: 501 per iteration) arrived.
received=$(sed -n 's/.*tracking samples received \([0-9]*\), printed \([0-9]*\).*/\1/p' "$T/monitor.log")
printed=$(sed -n 's/.*tracking samples received \([0-9]*\), printed \([0-9]*\).*/\2/p' "$T/monitor.log")
[ "${received:-0}" -ge $((3 * 501)) ] || fail "monitor received ${received:-?} tracking samples, want >= 1503"
[ "${printed:-0}" -eq $((3 * 101)) ] || fail "monitor printed ${printed:-?} tracking rows, want 303"
grep -q "summaries received [0-9]* (3 distinct iterations)" "$T/monitor.log" || fail "monitor summaries"
out=$("$PY" "$here/check_monitor_csv.py" "$T/mon.csv" "$T/ctl.jsonl" "$T/h.db" $RUN 50 5000 3) \
  || fail "CSV check"
stored=$(sed -n 's/^stored=//p' <<<"$out")
[ "$stored" -eq "$received" ] || fail "memory stored $stored trace rows, the monitor received $received"

# The late monitor got all three summaries, iteration 0's from the writer's history.
n=$(grep -c '^== summary' "$T/late.txt" || true)
[ "$n" -ge 3 ] || fail "late monitor printed $n summaries"
late_k=$(awk '/^== summary/ { getline; printf "%s ", $2 }' "$T/late.txt")
[[ " $late_k" == *" 0 "* ]] || fail "late monitor has no summary of iteration 0 (has: $late_k)"
grep -q "(3 distinct iterations)" "$T/late.log" || fail "late monitor: $(tail -1 "$T/late.log")"

sed -n 1p <<<"$out"
echo "ok: Cyclone monitor received $received tracking samples (printed $printed) and 3 summaries;" \
  "a late monitor got all 3 summaries"
