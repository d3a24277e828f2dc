#!/usr/bin/env bash
# Plant states are not trusted as physical. A plant whose states are outside
# the controller's plausible envelope (here a plant scenario starting at q1 = 1000 rad, a broken
# sensor as far as the controller can tell) never gets an iteration stored: the controller refuses
# the state (logged once, counted), aborts the trial and starts the iteration again; a plant with
# plausible states then completes the run, equal to fjm-sim.
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q --iterations 1 >"$T/sim.jsonl"
sed 's/initial_state: \[0.5, /initial_state: [1000.0, /' "$SHORT" >"$T/broken.yaml"
grep -q "initial_state: \[1000.0, " "$T/broken.yaml" || fail "could not derive the broken plant's scenario"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$T/broken.yaml" --run-id env
start controller "$CONTROLLER" --scenario "$SHORT" --run-id env --iterations 1 --json
wait_log "$T/controller.log" "outside the plausible envelope" 15
note "controller: $(grep -o "plant state of tick 0.*outside the plausible envelope" "$T/controller.log" | head -1)"
sleep 2
kill -0 "$PID_controller" 2>/dev/null || fail "the controller ended"
[ "$(grep -c "outside the plausible envelope" "$T/controller.log")" = 1 ] || fail "logged more than once"
aborted=$(grep -c "iteration 0 aborted by the controller at tick 0" "$T/plant.log" || true)
[ "$aborted" -ge 2 ] || fail "the plant's trial was not aborted and restarted ($aborted aborts)"
[ "$aborted" -le 30 ] || fail "the controller restarts without pause ($aborted aborts in ~2 s)"
[ "$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations WHERE run_id = 'env'")" = 0 ] ||
  fail "an iteration of implausible states was stored"
note "$aborted trials aborted at tick 0, nothing stored"
# The broken plant replaced by a sound one: the iteration completes, equal to fjm-sim.
kill -TERM "$PID_plant"
start plant2 "$PLANT" --scenario "$SHORT" --run-id env
wait "$PID_controller" || fail "controller exit $?"
grep '^{' "$T/controller.log" >"$T/ctl.jsonl"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || fail "JSON lines differ from fjm-sim"
grep -o "[0-9]* restarted trials ([0-9]* after an implausible plant state)" "$T/controller.log" ||
  fail "the final line does not count the implausible states"
echo "ok: implausible plant states are refused, never stored; the run completes with a sound plant"
