#!/usr/bin/env bash
# A foreign run on the same domain (its own plant and controller, the same memory) changes
# nothing: the run's JSON lines still equal fjm-sim, and the services count the foreign samples.
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
sed 's/kc: 0.07/kc: 0.09/' "$SHORT" >"$T/other.yaml"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id mine
start plant_foreign "$PLANT" --scenario "$T/other.yaml" --run-id intruder
start foreign "$CONTROLLER" --scenario "$T/other.yaml" --run-id intruder --iterations 3 --json
bounded 120 "$CONTROLLER" --scenario "$SHORT" --run-id mine --json >"$T/ctl.jsonl" 2>"$T/controller.log" || fail "controller"
wait "$PID_foreign" || fail "foreign controller"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || fail "JSON lines changed by the foreign run"
grep -q "of other runs" "$T/controller.log" || fail "no count of foreign samples"
grep -o "ignored plant states: [0-9]* of other runs" "$T/controller.log"
echo "ok: a foreign run on the same domain changes nothing"
