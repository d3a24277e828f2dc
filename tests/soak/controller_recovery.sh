#!/usr/bin/env bash
# Recovery after a controller SIGKILL, measured stage by stage.
#
# Recovery = from the SIGKILL of the controller (mid-trial) to the first command of the restarted
# controller that the plant applies (its "first command applied" line). The redone trial is not in
# it: the time to the next committed iteration is this recovery plus one trial plus the commit.
# The restarted controller is launched 100 ms after the kill, as a supervisor would.
#
# Stages (from the services' logs, ms after the kill):
#   up        the restarted controller logs its start ("looking for the learning memory")
#   request   it sent its resume request (the memory's five endpoints matched)
#   resumed   the restore was complete ("resumes at iteration")
#   start     the plant received the new trial's start
#   applied   the plant applied the first command of that trial  (= the recovery)
#
# The test bounds the part the services control, from the restarted controller's start (its
# node running, after the process start-up and the participant's creation: seconds on a machine
# loaded by other work) to the first command applied: the median over the kills at most
# FJM_RECOVERY_FACTOR (default 1.0) times the median trial time of the same run, and every kill
# at most 3 times that (trials of this short scenario take 0.5-3 s here, depending on the load):
# the bound moves with the machine, and a recovery that waits for a lease, a plant timeout or a
# repeat period fails it. Kill -> first command applied is reported per kill (the "applied"
# column).
#   bash tests/soak/controller_recovery.sh [--kills N]      (default 3; env FJM_RECOVERY_KILLS)
# Needs FJM_BIN and FJM_SRC as the service tests (ctest sets them).
source "$(dirname "$0")/../services/lib.sh"
KILLS=${FJM_RECOVERY_KILLS:-3}
FACTOR=${FJM_RECOVERY_FACTOR:-1.0}
[ "${1:-}" = --kills ] && KILLS=$2
ITER=$((KILLS + 3))
SC=$T/recovery.yaml
sed -E "s/^( *iterations:).*/\1 $ITER/" "$SHORT" >"$SC"

now_ms() { local t=$EPOCHREALTIME; echo $(( ${t%.*} * 1000 + 10#${t#*.} / 1000 )); }
# A log line's time ([HH:MM:SS.mmm], local time) as epoch ms (the run must not cross midnight).
day0=$(( $(date -d "$(date +%F)" +%s) * 1000 ))
line_ms() {  # line_ms FILE PATTERN [NTH]: the time of the NTH (default 1) line matching PATTERN
  local l
  l=$(grep -- "$2" "$1" | sed -n "${3:-1}p" | grep -o '^\[[0-9:.]*\]' | tr -d '[]') || true
  [ -n "$l" ] || { echo -1; return; }
  local h=${l:0:2} m=${l:3:2} s=${l:6:2} ms=${l:9:3}
  echo $(( day0 + ((10#$h * 60 + 10#$m) * 60 + 10#$s) * 1000 + 10#$ms ))
}

start memory "$MEMORY" --db "$T/h.db"
wait_log "$T/memory.log" "ready" 30
start plant "$PLANT" --scenario "$SC" --run-id rec
n=1
start controller1 "$CONTROLLER" --scenario "$SC" --run-id rec --json
pid=$PID_controller1
printf '%-5s %9s %9s %9s %9s %9s   %s\n' kill "up ms" "request" "resumed" "start" "applied" "(ms after the SIGKILL)"
recs=() own=()
for ((k = 1; k <= KILLS; k++)); do
  # Kill during iteration k+1's trial: 150 ms after its start (a trial takes 0.5-3 s here).
  wait_log "$T/plant.log" "iteration $k done" 60
  wait_log "$T/plant.log" "iteration $((k + 1)) started" 60
  sleep 0.15
  grep -q "iteration $((k + 1)) done" "$T/plant.log" && fail "iteration $((k + 1)) finished before the kill"
  starts_before=$(grep -c "iteration $((k + 1)) started" "$T/plant.log")
  t_kill=$(now_ms)
  kill -9 "$pid"
  wait "$pid" 2>/dev/null || true
  sleep 0.1
  n=$((n + 1))
  start controller$n "$CONTROLLER" --scenario "$SC" --run-id rec --json
  eval "pid=\$PID_controller$n"
  c=$T/controller$n.log
  wait_log "$c" "resumes at iteration $((k + 1))" 60
  # The restarted controller's trial: the next start of iteration k+1 in the plant's log, and
  # the first command the plant applied after it.
  wait_log "$T/plant.log" "iteration $((k + 1)) done" 60
  nth=$((starts_before + 1))
  t_up=$(line_ms "$c" "looking for the learning memory")
  t_req=$(line_ms "$c" "resume request sent")
  t_res=$(line_ms "$c" "resumes at iteration")
  t_start=$(line_ms "$T/plant.log" "iteration $((k + 1)) started" $nth)
  t_app=$(line_ms "$T/plant.log" "iteration $((k + 1)) .*first command applied" $nth)
  [ "$t_app" -ge 0 ] || fail "no first command applied after the kill $k (plant log: $(tail -5 "$T/plant.log"))"
  rel() { [ "$1" -ge 0 ] && echo $(( $1 - t_kill )) || echo -; }
  printf '%-5d %9s %9s %9s %9s %9s\n' "$k" "$(rel "$t_up")" "$(rel "$t_req")" "$(rel "$t_res")" \
    "$(rel "$t_start")" "$(rel "$t_app")"
  recs+=($(( t_app - t_kill )))
  [ "$t_up" -ge 0 ] || fail "no start line in $c"
  own+=($(( t_app - t_up )))
done
wait "$pid" || fail "the last controller exited $?"
# The run's own trial time: the median of the plant's uninterrupted trials.
walls=$(grep -o "done: [0-9]* ticks in [0-9.]*" "$T/plant.log" | awk '{print int($NF * 1000)}' | sort -n)
nw=$(echo "$walls" | grep -c .)
trial=$(echo "$walls" | sed -n "$(( (nw + 1) / 2 ))p")
"$FJM_BIN/history/fjm-history" --db "$T/h.db" iterations rec --json >"$T/history.jsonl"
"$SIM" "$SC" --json -q >"$T/sim.jsonl"
cmp -s "$T/sim.jsonl" "$T/history.jsonl" || fail "the history differs from fjm-sim"
median() { printf '%s\n' "$@" | sort -n | sed -n "$(( ($# + 1) / 2 ))p"; }
worst=$(printf '%s\n' "${own[@]}" | sort -n | tail -1)
med=$(median "${own[@]}")
bound=$(awk -v t="$trial" -v f="$FACTOR" 'BEGIN { printf "%d", t * f }')
echo "recovery, SIGKILL -> first command applied by the plant: ${recs[*]} ms (median $(median "${recs[@]}"))"
echo "recovery, restarted controller's start -> first command applied: ${own[*]} ms (median $med); trial median $trial ms (of $nw)"
[ "$med" -le "$bound" ] || fail "median recovery $med ms > $bound ms ($FACTOR x the run's median trial $trial ms)"
[ "$worst" -le $((3 * bound)) ] || fail "a recovery of $worst ms > $((3 * bound)) ms (3 x $FACTOR x the median trial $trial ms)"
echo "ok: $KILLS controller SIGKILLs; recovery from the restart median $med ms, at most $worst ms (trial $trial ms); history equals fjm-sim"
