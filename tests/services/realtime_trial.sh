#!/usr/bin/env bash
# fjm-plant --realtime end to end (normal scheduling: no privilege needed, and no timing goal: the
# machine may be loaded): one iteration of the short scenario (T = 1 s, 5 000 periods of 0.2 ms)
# runs to its end on the wall-clock grid. Asserts what holds on any machine:
#  - the plant reports the trial done with all its ticks and the realtime summary (all periods,
#    the late commands, their bursts when there are any);
#  - the trial took at least T of wall time and not much more: the grid is absolute and anchored
#    at the trial's start (a grid anchored in the past would run periods back to back and end
#    early; one restarted late at every period would drift long);
#  - the controller completed the run and the memory committed it.
source "$(dirname "$0")/lib.sh"
# controller.on_violation: monitor: on a loaded machine late commands can drive |eps1| to kc, and
# M1 would abort the trial; the constraint is not what this test is about
SCEN=$T/realtime.yaml
if grep -q "^  on_violation:" "$SHORT"; then
  sed 's/^  on_violation: .*/  on_violation: monitor/' "$SHORT" >"$SCEN"
else
  awk '{ print } /^controller:/ { print "  on_violation: monitor" }' "$SHORT" >"$SCEN"
fi
grep -q "^  on_violation: monitor" "$SCEN" || fail "could not set on_violation in $SCEN"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SCEN" --run-id rt --realtime --command-timeout 2000
wait_log "$T/plant.log" "plant ready" 20
"$CONTROLLER" --scenario "$SCEN" --run-id rt --iterations 1 --json >"$T/ctl.jsonl" 2>"$T/controller.log" ||
  fail "controller exit $?"
wait_log "$T/plant.log" "iteration 0 realtime:" 10
done_line=$(grep -o "iteration 0 done: .*" "$T/plant.log" | tail -1)
[ -n "$done_line" ] || fail "no 'iteration 0 done' from the plant"
echo "plant: $done_line"
grep -q "iteration 0 done: 5001 ticks in " <<<"$done_line" || fail "not 5001 ticks: $done_line"
wall=$(sed -n 's/.* ticks in \([0-9.]*\) s.*/\1/p' <<<"$done_line")
awk -v w="$wall" 'BEGIN { exit !(w >= 0.9995 && w < 3.0) }' ||
  fail "trial wall time $wall s: expected 1.000 s <= wall < 3 s (absolute grid)"
# the summary of the attempt that was done (on a loaded machine the controller may restart the
# trial after it, and a later attempt may be aborted: its summary has fewer periods)
summary=$(awk '/iteration 0 done: /{d=1; next} d && /iteration 0 realtime: /{sub(/.*iteration 0 realtime: /, "iteration 0 realtime: "); s=$0; d=0} END{print s}' "$T/plant.log")
echo "plant: $summary"
grep -Eq "^iteration 0 realtime: 5000 periods, [0-9]+ late commands \([0-9.]+%\); command latency p50 " <<<"$summary" ||
  fail "summary line: $summary"
late=$(sed -n 's/.* periods, \([0-9]*\) late commands.*/\1/p' <<<"$summary")
if [ "$late" -gt 0 ]; then
  grep -Eq "; late in [0-9]+ bursts? \(longest [0-9]+ periods?\): ticks [0-9]" <<<"$summary" ||
    fail "$late late commands but no bursts in: $summary"
else
  grep -q "late in" <<<"$summary" && fail "no late command but bursts listed: $summary"
fi
grep -q '"iteration": 0' "$T/ctl.jsonl" || fail "the controller printed no iteration 0"
grep -q "iteration 0 committed" "$T/controller.log" || fail "the controller did not report iteration 0 committed"
echo "ok: --realtime ran the trial on the wall-clock grid ($wall s for 1 s), $late late commands reported"
