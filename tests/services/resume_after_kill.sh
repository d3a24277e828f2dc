#!/usr/bin/env bash
# SIGKILL the controller in the middle of iteration 1 and start it again: it resumes at
# iteration 1, and the final JSON lines and stored trajectories equal an uninterrupted run's.
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id killed
# The uninterrupted reference run, stored in the same file under another run id.
start plant_ref "$PLANT" --scenario "$SHORT" --run-id ref
# Every foreground run bounded (a run of this scenario takes 5-10 s): a hang fails with the logs.
bounded 120 "$CONTROLLER" --scenario "$SHORT" --run-id ref --json >"$T/ref.jsonl" 2>"$T/ref.log" ||
  fail "reference run (exit $?)"
kill -9 "$PID_plant_ref"

start controller1 "$CONTROLLER" --scenario "$SHORT" --run-id killed --json --log-level debug
wait_log "$T/plant.log" "iteration 1 started"
# FJM_TEST_KILL_DELAY: shorter on a faster transport (a Cyclone DDS iteration of this scenario
# takes about 0.35 s, a Fast DDS one 0.5-0.9 s).
sleep "${FJM_TEST_KILL_DELAY:-0.1}"
kill -9 "$PID_controller1"
note "controller killed"
grep -q "iteration 1 done" "$T/plant.log" && fail "iteration 1 finished before the kill: not a mid-iteration kill"
last=$(sql "$T/h.db" "SELECT MAX(iteration) FROM iterations WHERE run_id = 'killed'")
[ "$last" = 0 ] || fail "after the kill the memory holds iterations up to '$last', expected 0"
# The plant notices (command timeout or lost liveliness) and waits for a new start.
wait_log "$T/plant.log" "aborted" 5
bounded 120 "$CONTROLLER" --scenario "$SHORT" --run-id killed --json --log-level debug \
  >"$T/second.jsonl" 2>"$T/controller2.log" || fail "restarted controller exit $?"
grep -q "resumes at iteration 1" "$T/controller2.log" || fail "did not resume at iteration 1"
grep '"iteration": 0' "$T/controller1.log" >"$T/killed.jsonl" || fail "first controller printed no iteration 0"
cat "$T/second.jsonl" >>"$T/killed.jsonl"
cmp "$T/sim.jsonl" "$T/killed.jsonl" || fail "JSON lines of the interrupted run differ from fjm-sim"
cmp "$T/ref.jsonl" "$T/killed.jsonl" || fail "JSON lines differ from the uninterrupted run"
cols="iteration, tick, t, delta_hat, theta_1, theta_2, theta_3, theta_4, theta_5, theta_6, theta_7, theta_8, theta_9, theta_10, theta_11"
d=$(sql "$T/h.db" "SELECT COUNT(*) FROM (SELECT $cols FROM learning WHERE run_id = 'killed' EXCEPT SELECT $cols FROM learning WHERE run_id = 'ref')")
n=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning WHERE run_id = 'killed'")
[ "$d" = 0 ] && [ "$n" = $((3 * 5001)) ] || fail "stored trajectories differ ($d of $n rows)"
# With controller.model_adaptation (FJM_TEST_SCENARIO=short_m1_T1_adapt.yaml) the identifier's state
# is restored from the memory: its stored rows and every checksum equal the uninterrupted run's.
mcols="iteration, idx, name, value"
md=$(sql "$T/h.db" "SELECT COUNT(*) FROM (SELECT $mcols FROM model_state WHERE run_id = 'killed' EXCEPT SELECT $mcols FROM model_state WHERE run_id = 'ref')")
m=$(sql "$T/h.db" "SELECT COUNT(*) FROM model_state WHERE run_id = 'killed'")
want=0; grep -q "^  model_adaptation:" "$SHORT" && want=15
[ "$md" = 0 ] && [ "$m" = "$want" ] || fail "stored model state differs ($md of $m rows, expected $want)"
sums=$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations a JOIN iterations b ON a.iteration = b.iteration WHERE a.run_id = 'killed' AND b.run_id = 'ref' AND a.checksum = b.checksum")
[ "$sums" = 3 ] || fail "checksums differ from the uninterrupted run ($sums of 3 equal)"
# With plant.measurement (FJM_TEST_SCENARIO=short_m1_T1_sensors.yaml) the lines carry the true-state figures.
if grep -q "^  measurement:" "$SHORT"; then
  [ "$(grep -c '"J_true": ' "$T/sim.jsonl")" -eq 3 ] || fail "no true-state figures with plant.measurement"
fi
# Secured: a handshake that hung made the controller start a new DDS participant (fjm-controller
# --handshake-stall); the results above are unchanged by it. Say how often.
n_new=$(cat "$T/ref.log" "$T/controller1.log" "$T/controller2.log" | grep -c "DDS participant again" || true)
[ "$n_new" = 0 ] || note "NEW PARTICIPANT: $n_new hung DDS-Security handshake(s) replaced by a new controller participant"
echo "ok: resumed at iteration 1; JSON lines and all $n stored learning samples and $m model_state rows equal the uninterrupted run"
