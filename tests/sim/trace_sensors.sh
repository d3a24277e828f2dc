#!/usr/bin/env bash
# plant.measurement in fjm-sim: --trace adds a last column x1_true (x1 is the
# measured angle: a multiple of the resolution, within half a step of the true one); the table
# and the JSON lines add the true-state figures; a scenario without the section keeps the trace
# format of fjm-history export (no x1_true) and no J_true; --db records the measured trace.
FJM_BIN=${FJM_BIN:-.} FJM_SRC=${FJM_SRC:?}
source "$FJM_SRC/tests/services/lib.sh"
SIM=${FJM_SIM:-$FJM_BIN/sim/fjm-sim}
[ -x "$SIM" ] || fail "no fjm-sim at $SIM"
SENS=$FJM_SRC/tests/services/short_m1_T1_sensors.yaml
PLAIN=$FJM_SRC/deploy/scenarios/short_m1_T1.yaml

"$SIM" "$SENS" -q --iterations 2 --trace "$T/s.csv" --trace-every 7 >"$T/table.txt" || fail "fjm-sim exit $?"
head -1 "$T/table.txt" | grep -q "J_true" || fail "no J_true column in the table: $(head -1 "$T/table.txt")"
"$SIM" "$SENS" -q --iterations 2 --json >"$T/s.jsonl" || fail "fjm-sim --json exit $?"
[ "$(grep -c '"J_true": ' "$T/s.jsonl")" = 2 ] || fail "JSON lines without J_true: $(cat "$T/s.jsonl")"
python3 "$FJM_SRC/tests/sim/trace_sensors_csv.py" "$T/s.csv" || fail "trace check"
"$SIM" "$PLAIN" -q --iterations 1 --trace "$T/p.csv" --trace-every 1000 >"$T/plain.txt" || fail "plain exit $?"
[ "$(head -1 "$T/p.csv")" = "iteration,tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat" ] \
  || fail "trace header without measurement changed: $(head -1 "$T/p.csv")"
grep -q "J_true" "$T/plain.txt" && fail "J_true without a measurement section"
"$SIM" "$PLAIN" -q --iterations 1 --json | grep -q "J_true" && fail "J_true in the JSON without a measurement section"
# --db stores the trace the controller saw (measured x1), as fjm-memory stores fjm-controller's.
"$SIM" "$SENS" -q --iterations 1 --db "$T/h.db" --run-id s --trace "$T/d.csv" >/dev/null || fail "--db exit $?"
n=$(sql "$T/h.db" "SELECT COUNT(*) FROM traces WHERE run_id = 's'")
m=$(($(wc -l <"$T/d.csv") - 1))
[ "$n" = "$m" ] || fail "stored trace rows $n, trace file rows $m"
python3 "$FJM_SRC/tests/sim/trace_sensors_db.py" "$T/h.db" "$T/d.csv" || fail "stored x1 differs from the trace's"
echo "ok: trace x1 measured + x1_true, true-state figures only with plant.measurement, --db stores the measured trace"
