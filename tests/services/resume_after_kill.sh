#!/usr/bin/env bash
# SIGKILL the controller in the middle of iteration 1 and start it again: it resumes at
# iteration 1, and the final JSON lines and stored trajectories equal an uninterrupted run's.
# Twice: the short paper M1 scenario, and the same with controller.model_adaptation on (issue 9,
# $ADAPT: the identifier's state is restored from the memory; its stored rows equal too).
source "$(dirname "$0")/lib.sh"
start memory "$MEMORY" --db "$T/h.db"
for c in killed:"$SHORT" killed-adapt:"$ADAPT"; do
  id=${c%%:*}; scen=${c#*:}; v=${id//-/_}  # v: the id as a shell name
  "$SIM" "$scen" --json -q >"$T/sim-$id.jsonl"
  start "plant_$v" "$PLANT" --scenario "$scen" --run-id "$id"
  # The uninterrupted reference run, stored in the same file under another run id.
  start "plant_ref_$v" "$PLANT" --scenario "$scen" --run-id "ref-$id"
  "$CONTROLLER" --scenario "$scen" --run-id "ref-$id" --json >"$T/ref-$id.jsonl" 2>"$T/ref-$id.log" \
    || fail "reference run ($id)"
  pid_var="PID_plant_ref_$v"; kill -9 "${!pid_var}"

  start "controller1_$v" "$CONTROLLER" --scenario "$scen" --run-id "$id" --json --log-level debug
  wait_log "$T/plant_$v.log" "iteration 1 started"
  sleep 0.1
  pid_var="PID_controller1_$v"; kill -9 "${!pid_var}"
  note "controller killed ($id)"
  grep -q "iteration 1 done" "$T/plant_$v.log" && fail "iteration 1 finished before the kill: not a mid-iteration kill ($id)"
  last=$(sql "$T/h.db" "SELECT MAX(iteration) FROM iterations WHERE run_id = '$id'")
  [ "$last" = 0 ] || fail "after the kill the memory holds iterations up to '$last', expected 0 ($id)"
  # The plant notices (command timeout or lost liveliness) and waits for a new start.
  wait_log "$T/plant_$v.log" "aborted" 5
  "$CONTROLLER" --scenario "$scen" --run-id "$id" --json >"$T/second-$id.jsonl" 2>"$T/controller2-$id.log" \
    || fail "restarted controller exit $? ($id)"
  grep -q "resumes at iteration 1" "$T/controller2-$id.log" || fail "did not resume at iteration 1 ($id)"
  grep '"iteration": 0' "$T/controller1_$v.log" >"$T/killed-$id.jsonl" || fail "first controller printed no iteration 0 ($id)"
  cat "$T/second-$id.jsonl" >>"$T/killed-$id.jsonl"
  cmp "$T/sim-$id.jsonl" "$T/killed-$id.jsonl" || fail "JSON lines of the interrupted run differ from fjm-sim ($id)"
  cmp "$T/ref-$id.jsonl" "$T/killed-$id.jsonl" || fail "JSON lines differ from the uninterrupted run ($id)"
  cols="iteration, tick, t, delta_hat, theta_1, theta_2, theta_3, theta_4, theta_5, theta_6, theta_7, theta_8, theta_9, theta_10, theta_11"
  d=$(sql "$T/h.db" "SELECT COUNT(*) FROM (SELECT $cols FROM learning WHERE run_id = '$id' EXCEPT SELECT $cols FROM learning WHERE run_id = 'ref-$id')")
  n=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning WHERE run_id = '$id'")
  [ "$d" = 0 ] && [ "$n" = $((3 * 5001)) ] || fail "stored trajectories differ ($d of $n rows, $id)"
  mcols="iteration, idx, name, value"
  md=$(sql "$T/h.db" "SELECT COUNT(*) FROM (SELECT $mcols FROM model_state WHERE run_id = '$id' EXCEPT SELECT $mcols FROM model_state WHERE run_id = 'ref-$id')")
  m=$(sql "$T/h.db" "SELECT COUNT(*) FROM model_state WHERE run_id = '$id'")
  want=0; [ "$id" = killed-adapt ] && want=15
  [ "$md" = 0 ] && [ "$m" = "$want" ] || fail "stored model state differs ($md of $m rows, expected $want, $id)"
  sums=$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations a JOIN iterations b ON a.iteration = b.iteration WHERE a.run_id = '$id' AND b.run_id = 'ref-$id' AND a.checksum = b.checksum")
  [ "$sums" = 3 ] || fail "checksums differ from the uninterrupted run ($id)"
  echo "ok ($id): resumed at iteration 1; JSON lines, all $n stored learning samples and $m model_state rows equal the uninterrupted run"
done
