#!/usr/bin/env bash
# A plant started with another --run-id than its controller's. Each side says
# at once (within a few seconds, not at its final line) what it sees: the plant names the START
# of the other run it ignores and its own run id; the controller says that no plant answers its
# run id and, once a plant of another run publishes states, names that run id.
source "$(dirname "$0")/lib.sh"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id theirs
t0=$(date +%s%N)
start controller "$CONTROLLER" --scenario "$SHORT" --run-id mine --plant-timeout 1000 --iterations 1
wait_log "$T/plant.log" "start of iteration 0 of run 'mine' ignored: this plant serves run 'theirs'" 10
note "plant: $(grep -o "start of iteration 0 of run 'mine' ignored.*" "$T/plant.log")"
wait_log "$T/controller.log" "no plant answers run 'mine'" 10
grep -q "no plant answers run 'mine'.*no plant state of any run seen" "$T/controller.log" ||
  fail "the controller does not say that it saw no plant state at all"
note "controller after $(( ($(date +%s%N) - t0) / 1000000 )) ms: $(grep -o "no plant answers.*" "$T/controller.log" | head -1)"
[ "$(grep -c "of run 'mine' ignored" "$T/plant.log")" = 1 ] || fail "the plant names the foreign run more than once"
# A controller of the plant's run: the plant serves it, and the first controller now names the
# run id the plant on the domain serves.
"$CONTROLLER" --scenario "$SHORT" --run-id theirs --iterations 1 >/dev/null 2>"$T/theirs.log" ||
  fail "the controller of run 'theirs' failed"
wait_log "$T/controller.log" "plant state of run 'theirs' ignored: this controller runs 'mine'" 10
wait_log "$T/controller.log" "no plant answers run 'mine'.*plant states seen of run 'theirs'" 10
note "controller: $(grep -o "no plant answers run 'mine'.*plant states seen of run 'theirs'.*" "$T/controller.log" | head -1)"
kill -0 "$PID_controller" 2>/dev/null || fail "the controller of run 'mine' ended"
[ "$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations WHERE run_id = 'mine'")" = 0 ] || fail "run 'mine' stored an iteration"
echo "ok: a plant of another run id and its controller each say at once what they see"
