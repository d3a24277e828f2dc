#!/usr/bin/env bash
# One plant and one controller per trial, under DDS-Security, against valid identities of the
# cell used a second time (DDS-Security authenticates identities, not how many hold one):
#  A. a second fjm-plant with the plant identity joins the run: the controller uses the states of
#     one plant per trial, refuses the other's (counted, both participants named in a warning),
#     counts none as out of order, and the JSON lines equal fjm-sim's;
#  B. a second controller identity (fjm-probe --role controller) answers every state with its
#     own command and sends an ABORT every 100 ms: the plant refuses them all (counted, named),
#     applies no ABORT but the controller's own, and the JSON lines equal fjm-sim's.
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
make_pki "$T/pki"
export FJM_SECURITY=$T/pki
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"

# --- A. two plants on the run
start memory "$MEMORY" --db "$T/h.db"
start plant1 "$PLANT" --scenario "$SHORT" --run-id dup
start plant2 "$PLANT" --scenario "$SHORT" --run-id dup
wait_log "$T/plant1.log" "plant ready" 15; wait_log "$T/plant2.log" "plant ready" 15
timeout 150 "$CONTROLLER" --scenario "$SHORT" --run-id dup --json >"$T/dup.jsonl" 2>"$T/controller.log" ||
  { tail -5 "$T/controller.log"; fail "controller exit $? with two plants"; }
cmp "$T/sim.jsonl" "$T/dup.jsonl" || { diff "$T/sim.jsonl" "$T/dup.jsonl" | head -4; fail "JSON lines differ from fjm-sim with two plants"; }
final=$(grep "run 'dup' complete" "$T/controller.log") || fail "no final line"
ooo=$(sed -n 's/.* \([0-9]*\) out of order.*/\1/p' <<<"$final")
[ "$ooo" = 0 ] || fail "the controller counted $ooo out-of-order states with two plants: $final"
refused=$(sed -n 's/.*; \([0-9]*\) samples of another participant than the trial.s plant.*/\1/p' <<<"$final")
[ -n "$refused" ] && [ "$refused" -gt 0 ] || fail "the controller refused no state of the second plant: $final"
warn=$(grep -m1 "from participant .* ignored: this trial's plant is participant" "$T/controller.log") ||
  fail "no warning naming the two plant participants"
note "two plants: ${warn#*\[warning\] }"
note "two plants: $refused states of the second plant refused, 0 out of order, JSON == fjm-sim"
for p in plant1 plant2; do kill -TERM "$(eval echo "\$PID_$p")" 2>/dev/null || true; done
wait "$PID_plant1" "$PID_plant2" 2>/dev/null || true

# --- B. a second controller identity against the plant
start plant "$PLANT" --scenario "$SHORT" --run-id att
wait_log "$T/plant.log" "plant ready" 15
probe rogue --run-id att --seconds 200 --until "$T/stop" --security "$T/pki" --role controller inject abort
wait_log "$T/rogue.out" "first match fjm/control_command" 30
t0=$(date +%s)
timeout 150 "$CONTROLLER" --scenario "$SHORT" --run-id att --json >"$T/att.jsonl" 2>"$T/controller_att.log" ||
  { tail -5 "$T/controller_att.log"; fail "controller exit $? beside a second controller"; }
secs=$(( $(date +%s) - t0 ))
touch "$T/stop"
wait_probe rogue
kill -TERM "$PID_plant" 2>/dev/null || true; wait "$PID_plant" 2>/dev/null || true
cmp "$T/sim.jsonl" "$T/att.jsonl" || { diff "$T/sim.jsonl" "$T/att.jsonl" | head -4; fail "JSON lines differ from fjm-sim beside a second controller"; }
[ "$(value rogue published fjm/trial_command)" -gt 0 ] && [ "$(value rogue published fjm/control_command)" -gt 0 ] ||
  fail "the second controller sent nothing"
[ "$(value rogue matched fjm/control_command)" -ge 1 ] || fail "the second controller's writer did not match the plant (the attack did not happen)"
line=$(grep "ignored samples" "$T/plant.log") || fail "no 'ignored samples' line"
prefused=$(sed -n 's/.*; \([0-9]*\) samples of another participant than the trial.s controller.*/\1/p' <<<"$line")
[ -n "$prefused" ] && [ "$prefused" -gt 0 ] || fail "the plant refused nothing of the second controller: $line"
restarts=$(sed -n 's/.*; \([0-9]*\) restarted trials.*/\1/p' "$T/controller_att.log")
aborts=$(grep -c "aborted by the controller at tick" "$T/plant.log" || true)
[ "$aborts" -le "${restarts:-0}" ] || fail "the plant applied $aborts ABORTs, the controller sent ${restarts:-0}"
grep -q "from participant .* ignored: this trial's controller is participant" "$T/plant.log" ||
  fail "no warning naming the two controller participants"
note "second controller: $(value rogue published fjm/control_command) commands and $(value rogue published fjm/trial_command) ABORTs sent, $prefused refused by the plant, $aborts ABORTs applied ($restarts restarts), run ${secs} s, JSON == fjm-sim"
echo "ok: one plant and one controller per trial"
