#!/usr/bin/env bash
# Soak: random SIGKILLs and SIGSTOP/SIGCONT of every service (plant, controller, memory) during
# 10-iteration runs of a short scenario, with the killed services restarted like a supervisor
# would. At the end every run's history (fjm-history iterations --json) equals fjm-sim's JSON
# byte for byte, every iteration has all its trace rows (501) and learning rows (5001), and the
# file passes PRAGMA integrity_check. Prints per kind of fault the count and the recovery time:
# from the fault (the kill, or the SIGSTOP) to the next progress (the next iteration committed,
# as the memory logs it).
#
#   bash tests/soak/soak.sh [--rounds N] [--seed S] [--iterations K]
#   env: FJM_SOAK_ROUNDS (default 2: about 1-2 minutes), FJM_SOAK_SEED (default: random),
#        FJM_SOAK_ITERATIONS (default 10), FJM_SOAK_MAX_STOP_MS (longest SIGSTOP, default 2000),
#        FJM_SOAK_PROGRESS_TIMEOUT (s without progress after a fault that fails the soak, 120),
#        FJM_SOAK_KEEP=DIR (copy the logs and the database there; a failure keeps them anyway).
#   A long soak: FJM_SOAK_ROUNDS=30 bash tests/soak/soak.sh (about 25 minutes).
# The seed is printed first: the same seed replays the same sequence of faults (service, kind,
# delays); the moments they hit depend on the machine's timing.
# Needs FJM_BIN (the build's services directory) and FJM_SRC, as the service tests
# (ctest sets them); without them: FJM_BIN=build/services FJM_SRC=. bash tests/soak/soak.sh
source "$(dirname "$0")/../services/lib.sh"

ROUNDS=${FJM_SOAK_ROUNDS:-2}
SEED=${FJM_SOAK_SEED:-$(( $(od -An -N2 -tu2 /dev/urandom) ))}
ITER=${FJM_SOAK_ITERATIONS:-10}
MAX_STOP_MS=${FJM_SOAK_MAX_STOP_MS:-2000}
PROGRESS_TIMEOUT=${FJM_SOAK_PROGRESS_TIMEOUT:-120}
while [ $# -gt 0 ]; do
  case $1 in
    --rounds) ROUNDS=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --iterations) ITER=$2; shift 2 ;;
    *) fail "unknown argument '$1' (--rounds N, --seed S, --iterations K)" ;;
  esac
done
echo "soak: seed $SEED ($ROUNDS rounds of $ITER iterations; replay: FJM_SOAK_SEED=$SEED FJM_SOAK_ROUNDS=$ROUNDS)"
RANDOM=$SEED
HIST=$FJM_BIN/history/fjm-history

SC=$T/soak.yaml
sed -E "s/^( *iterations:).*/\1 $ITER/" "$SHORT" >"$SC"
grep -q "iterations: $ITER\$" "$SC" || fail "could not set iterations in $SC"
"$SIM" "$SC" --json -q >"$T/sim.jsonl" || fail "fjm-sim"
[ "$(wc -l <"$T/sim.jsonl")" = "$ITER" ] || fail "fjm-sim printed $(wc -l <"$T/sim.jsonl") lines, expected $ITER"

# A stopped process would not see the cleanup's SIGTERM: continue everything first.
soak_exit() {
  local rc=$?
  set +e  # (exit $rc) below must not end the trap before cleanup ran
  for p in "${PIDS[@]}"; do kill -CONT "$p" 2>/dev/null; done
  (exit $rc)
  cleanup
}
trap soak_exit EXIT

now_ms() { local t=$EPOCHREALTIME; echo $(( ${t%.*} * 1000 + 10#${t#*.} / 1000 )); }
rand_ms() { echo $(( $1 + (RANDOM * 32768 + RANDOM) % ($2 - $1 + 1) )); }
sleep_ms() { sleep "$(printf '%d.%03d' $(($1 / 1000)) $(($1 % 1000)))"; }

declare -A PID INC
ROUND=0 RUN=""
# launch SERVICE: (re)starts one service, its logs in $T/rROUND.SERVICE.INCARNATION.log.
launch() {
  local s=$1 n=$(( ${INC[$1]:-0} + 1 )) log
  INC[$s]=$n
  case $s in
    memory) log=$T/memory.$n.log
            "$MEMORY" --db "$T/h.db" >"$log" 2>&1 & ;;
    plant) log=$T/r$ROUND.plant.$n.log
           "$PLANT" --scenario "$SC" --run-id "$RUN" >"$log" 2>&1 & ;;
    controller) log=$T/r$ROUND.controller.$n.log
                "$CONTROLLER" --scenario "$SC" --run-id "$RUN" --json \
                  >"$T/r$ROUND.controller.$n.jsonl" 2>"$log" & ;;
  esac
  PID[$s]=$!
  PIDS+=($!)
}
# Progress: the iterations of this round's run committed so far (the memory logs each commit; a
# controller prints its JSON line after the commit, so a kill between the two loses the line).
progress() {
  cat "$T"/memory.*.log | { grep -o "run '$RUN' iteration [0-9]* committed" || true; } | sort -u | wc -l
}
alive() { kill -0 "${PID[$1]}" 2>/dev/null; }

# The controller exits on its own only at the end of the run (0) or on an error: anything but 0
# fails the soak. The memory and the plant never exit on their own.
CONTROLLER_DONE=0
check_services() {
  local s
  for s in memory plant; do alive $s || fail "$s exited on its own ($(tail -3 "$T"/*$s.${INC[$s]}.log))"; done
  if ! alive controller && [ $CONTROLLER_DONE = 0 ]; then
    local rc=0
    wait "${PID[controller]}" || rc=$?
    [ $rc = 0 ] || fail "controller exited $rc: $(tail -3 "$T/r$ROUND.controller.${INC[controller]}.log")"
    CONTROLLER_DONE=1
  fi
}

# Recovery times per kind, in ms: REC[kind] = "t1 t2 ..." (to the next committed iteration),
# APP[kind] (to the first command applied in a trial started after the fault).
declare -A REC APP
# A log line's time ([HH:MM:SS.mmm], local) as epoch ms; the soak must not cross midnight.
DAY0=$(( $(date -d "$(date +%F)" +%s) * 1000 ))
first_applied_after() {
  local l h m s ms t
  while read -r l; do
    h=${l:1:2} m=${l:4:2} s=${l:7:2} ms=${l:10:3}
    t=$(( DAY0 + ((10#$h * 60 + 10#$m) * 60 + 10#$s) * 1000 + 10#$ms ))
    # (a trial started before the fault applies its first command within a tick: skip those)
    [ "$t" -gt "$1" ] && { echo "$t"; return; }
  done < <(cat "$T"/r$ROUND.plant.*.log | grep -o '^\[[0-9:.]*\].*first command applied' | sort)
  return 0
}
KINDS=""
SERVICES=(plant controller memory)

launch memory
wait_log "$T/memory.1.log" "ready" 30
T_START=$(now_ms)
for ((ROUND = 1; ROUND <= ROUNDS; ROUND++)); do
  RUN=soak$ROUND
  INC[plant]=0 INC[controller]=0 CONTROLLER_DONE=0
  launch plant
  launch controller
  note "round $ROUND: run '$RUN'"
  while :; do
    # Wait for the round's next progress (or its end), then a random delay into the next iteration.
    p=$(progress)
    [ "$p" -ge "$ITER" ] && break
    delay=$(rand_ms 50 1200)
    s=${SERVICES[$((RANDOM % 3))]}
    kind=$([ $((RANDOM % 2)) = 0 ] && echo kill || echo stop)
    stop_ms=$(rand_ms 200 "$MAX_STOP_MS")
    sleep_ms "$delay"
    check_services
    p=$(progress)
    [ "$p" -ge "$ITER" ] && break
    [ $CONTROLLER_DONE = 1 ] && fail "the controller exited 0 after $p of $ITER iterations"
    t_fault=$(now_ms)
    if [ "$kind" = kill ]; then
      kill -KILL "${PID[$s]}" 2>/dev/null || true
      wait "${PID[$s]}" 2>/dev/null || true
      sleep 0.1  # the supervisor notices and restarts
      launch "$s"
      label="$s SIGKILL"
    else
      kill -STOP "${PID[$s]}"
      sleep_ms "$stop_ms"
      kill -CONT "${PID[$s]}"
      label="$s SIGSTOP"
    fi
    extra=""; [ "$kind" = stop ] && extra=" for $stop_ms ms"
    note "round $ROUND, $p iterations committed, ${delay} ms after the last progress: $label$extra"
    # Recovery: the next iteration committed after the fault.
    while [ "$(progress)" -le "$p" ]; do
      check_services
      [ $CONTROLLER_DONE = 1 ] && [ "$(progress)" -le "$p" ] && fail "the controller exited 0 without progress"
      [ $(( $(now_ms) - t_fault )) -le $((PROGRESS_TIMEOUT * 1000)) ] \
        || fail "no progress within ${PROGRESS_TIMEOUT} s after $label (round $ROUND, $p iterations)"
      sleep 0.02
    done
    r=$(( $(now_ms) - t_fault ))
    case " $KINDS " in *" ${label// /_} "*) ;; *) KINDS="$KINDS ${label// /_}" ;; esac
    REC[${label// /_}]="${REC[${label// /_}]:-} $r"
    # The other measure: from the fault to the first command a plant applied in a trial started
    # after it (the redone trial not included); the plant logs it at the first tick of every trial.
    a=$(first_applied_after "$t_fault")
    [ -n "$a" ] && APP[${label// /_}]="${APP[${label// /_}]:-} $(( a - t_fault ))"
  done
  # The round ends with the controller's exit 0 (a resumed one finds the run complete).
  for ((i = 0; i < 3000; i++)); do check_services; [ $CONTROLLER_DONE = 1 ] && break; sleep 0.01; done
  [ $CONTROLLER_DONE = 1 ] || fail "round $ROUND: the controller did not exit after the last iteration"
  kill -TERM "${PID[plant]}"; wait "${PID[plant]}" || true
done
T_END=$(now_ms)
kill -CONT "${PID[memory]}" 2>/dev/null || true
kill -TERM "${PID[memory]}"; wait "${PID[memory]}" || fail "memory exit $? at the end"

# The history of every round equals fjm-sim's, with every trace and learning row.
for ((ROUND = 1; ROUND <= ROUNDS; ROUND++)); do
  RUN=soak$ROUND
  "$HIST" --db "$T/h.db" iterations "$RUN" --json >"$T/$RUN.history.jsonl" || fail "fjm-history $RUN: exit $?"
  cmp -s "$T/sim.jsonl" "$T/$RUN.history.jsonl" || fail "$RUN: history differs from fjm-sim"
  # Every line a controller printed is fjm-sim's line of that iteration, none twice (a line can be
  # missing: a controller killed between the commit and the print).
  cat "$T"/r$ROUND.controller.*.jsonl >"$T/$RUN.printed.jsonl"
  [ -z "$(grep -vxFf "$T/sim.jsonl" "$T/$RUN.printed.jsonl")" ] || fail "$RUN: a controller printed a line fjm-sim did not"
  [ -z "$(sort "$T/$RUN.printed.jsonl" | uniq -d)" ] || fail "$RUN: a line printed twice"
  bad=$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations WHERE run_id = '$RUN' AND trace_rows != 501")
  [ "$bad" = 0 ] || fail "$RUN: $bad iterations without 501 trace rows"
  bad=$(sql "$T/h.db" "SELECT COUNT(*) FROM (SELECT iteration, COUNT(*) AS c FROM traces WHERE run_id = '$RUN' GROUP BY iteration) WHERE c != 501")
  rows=$(sql "$T/h.db" "SELECT COUNT(*) FROM traces WHERE run_id = '$RUN'")
  [ "$bad" = 0 ] && [ "$rows" = $((ITER * 501)) ] || fail "$RUN: $rows trace rows ($bad iterations with another count)"
  rows=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning WHERE run_id = '$RUN'")
  [ "$rows" = $((ITER * 5001)) ] || fail "$RUN: $rows learning rows, expected $((ITER * 5001))"
done
ic=$(sql "$T/h.db" "PRAGMA integrity_check")
[ "$ic" = ok ] || fail "integrity_check: $ic"

# Report: per kind the count and the recovery times (ms): median and max.
walls=$(cat "$T"/r*.controller.*.log | grep -o '([0-9.]* s wall)' | grep -o '[0-9.]*' | sort -n)
nw=$(echo "$walls" | grep -c . || true)
echo "soak: $ROUNDS x $ITER iterations in $(( (T_END - T_START) / 1000 )) s; an iteration's trial takes $(echo "$walls" | sed -n "$(( (nw + 1) / 2 ))p") s (median of $nw)"
total=0
printf '%-20s %5s %9s %9s %9s  %s\n' "fault" count "min ms" "median ms" "max ms" "recovery: fault -> next iteration committed"
stats() {  # min median max of the numbers in $1
  local v n
  v=$(echo $1 | tr ' ' '\n' | sort -n)
  n=$(echo "$v" | grep -c .)
  echo "$n $(echo "$v" | head -1) $(echo "$v" | sed -n "$(( (n + 1) / 2 ))p") $(echo "$v" | tail -1)"
}
for k in $KINDS; do
  read -r n lo med hi <<<"$(stats "${REC[$k]}")"
  total=$((total + n))
  printf '%-20s %5d %9d %9d %9d\n' "${k//_/ }" "$n" "$lo" "$med" "$hi"
done
printf '%-20s %5s %9s %9s %9s  %s\n' "fault" count "min ms" "median ms" "max ms" "fault -> first command applied in a new trial"
for k in $KINDS; do
  case $k in *SIGKILL) ;; *) continue ;; esac  # (after a SIGSTOP the same trial may go on)
  [ -n "${APP[$k]:-}" ] || continue
  read -r n lo med hi <<<"$(stats "${APP[$k]}")"
  printf '%-20s %5d %9d %9d %9d\n' "${k//_/ }" "$n" "$lo" "$med" "$hi"
done
[ -n "${FJM_SOAK_KEEP:-}" ] && cp -r "$T" "$FJM_SOAK_KEEP" && echo "soak: logs copied to $FJM_SOAK_KEEP"
echo "ok: seed $SEED, $total faults; every history equals fjm-sim, $((ROUNDS * ITER)) iterations with 501 trace and 5001 learning rows each, integrity_check ok"
