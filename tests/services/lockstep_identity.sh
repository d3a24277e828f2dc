#!/usr/bin/env bash
# Three processes on the short paper M1 scenario (T = 1 s, 3 iterations): the controller's JSON
# lines are byte-identical to fjm-sim --json, and the memory holds every sample (FJM_TEST_SCENARIO:
# the same on another short scenario).
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id ident
bounded 120 "$CONTROLLER" --scenario "$SHORT" --run-id ident --json >"$T/ctl.jsonl" 2>"$T/controller.log" \
  || fail "controller exit $?"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || { diff "$T/sim.jsonl" "$T/ctl.jsonl" | head; fail "JSON lines differ"; }
[ "$(wc -l <"$T/ctl.jsonl")" -eq 3 ] || fail "expected 3 iterations"
n=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning WHERE run_id = 'ident'")
[ "$n" -eq $((3 * 5001)) ] || fail "learning rows: $n"
[ "$(sql "$T/h.db" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check"
# With controller.model_adaptation (FJM_TEST_SCENARIO=short_m1_T1_adapt.yaml) the identifier's state
# (5 values an iteration) is stored with the learning; without it there is none.
m=$(sql "$T/h.db" "SELECT COUNT(*) FROM model_state WHERE run_id = 'ident'")
want=0; grep -q "^  model_adaptation:" "$SHORT" && want=15
[ "$m" -eq "$want" ] || fail "model_state rows: $m, expected $want"
# With plant.measurement (FJM_TEST_SCENARIO=short_m1_T1_sensors.yaml) the lines carry the true-state figures.
if grep -q "^  measurement:" "$SHORT"; then
  [ "$(grep -c '"J_true": ' "$T/sim.jsonl")" -eq 3 ] || fail "no true-state figures with plant.measurement"
fi
echo "ok: distributed JSON lines == fjm-sim --json ($(wc -l <"$T/ctl.jsonl") iterations), $n learning rows, $m model_state rows"
