#!/usr/bin/env bash
# Benchmark of the real-time mode (not a test: prints a table and JSON lines, asserts nothing).
#   bash tests/bench/bench_realtime.sh [BUILD_DIR]
# fjm-plant --realtime and fjm-controller on the paper scenario (paper_m1_kc0.07: T = 6 s,
# dt = 0.2 ms, 5 kHz, 30 000 periods), one iteration per trial, FJM_BENCH_TRIALS (3) trials in
# each of four cases: {quiet, a CPU hog pinned to CPU 1 (taskset -c 1 sh -c 'while :; do :; done')}
# x {normal scheduling, --rt-priority FJM_RT_PRIORITY (50)}. Per case: late commands (the periods
# whose command had not arrived when the period began) and the command latency (from a period's
# start, when the plant stamps and writes state(i), to the arrival of command(i) in the plant's
# listener: p50, p99, p99.9, max over the trials' histograms). A command is late when it had not
# arrived when its period ran or arrived after the period was due (on the absolute grid). A trial
# the controller aborts (M1: |eps1| >= kc, which late commands can cause) counts its periods up to
# the abort and is marked in the table.
# FJM_BENCH_DT (e.g. 0.001) runs the scenario at another step; FJM_BENCH_PLANT_ARGS /
# FJM_BENCH_CONTROLLER_ARGS add flags in the rt cases (e.g. "--cpu 0", "--profile FILE").
# Writes the table and the histograms into FJM_BENCH_OUT (default BUILD_DIR/bench_realtime):
#   realtime_latency.md (the table), realtime_latency.png (the histograms, gnuplot:
#   bench_realtime_plot.py, which can draw it again from the .dat alone),
#   realtime_latency.dat (us, then the count of each case).
# Also prints the load (uptime) before and after and the scheduling of the plant's threads.
# First, fjm-stall-probe spins on every CPU for FJM_BENCH_PROBE_S (6) s (0: skipped), at normal
# scheduling and, when an rt case is run, at SCHED_FIFO FJM_RT_PRIORITY too, and writes
# realtime_floor.md: the share of the periods in which this machine took a spinning thread's CPU
# away for longer than 20..1000 us, the floor of the late commands whatever the software does.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$top/build}
bin=$build/services
out=${FJM_BENCH_OUT:-$build/bench_realtime}
trials=${FJM_BENCH_TRIALS:-3}
prio=${FJM_RT_PRIORITY:-50}
cases=${FJM_BENCH_CASES:-"quiet-normal quiet-rt hog-normal hog-rt"}
scen=${FJM_BENCH_SCENARIO:-$top/deploy/scenarios/paper_m1_kc0.07.yaml}
export FJM_DOMAIN=${FJM_DOMAIN:-$((80 + $$ % 30))}
export FJM_QOS_PROFILE=$top/deploy/qos/fjm_fastdds_profiles.xml
T=$(mktemp -d)
pids=()
hog=""
cleanup() {
  [ -n "$hog" ] && kill "$hog" 2>/dev/null || true
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$T"
}
trap cleanup EXIT
mkdir -p "$out"
if [ -n "${FJM_BENCH_DT:-}" ]; then  # e.g. FJM_BENCH_DT=0.001: the same scenario at 1 kHz
  sed "s/^\(  dt: \)[0-9.]*/\1$FJM_BENCH_DT/" "$scen" >"$T/scenario.yaml"; scen=$T/scenario.yaml
fi

echo "load before: $(uptime)"
if [ "${FJM_BENCH_PROBE_S:-6}" != 0 ]; then
  period_us=$(python3 -c "import sys; print(round(float(sys.argv[1]) * 1e6))" \
    "$(sed -n 's/^  dt: *\([0-9.e-]*\).*/\1/p' "$scen" | head -1)")
  probe=("$build/tests/bench/fjm-stall-probe" --seconds "${FJM_BENCH_PROBE_S:-6}" --period-us "$period_us")
  { echo "normal scheduling:"; echo; "${probe[@]}"; } >"$out/realtime_floor.md"
  if [[ " $cases " == *"-rt "* ]]; then
    { echo; echo "SCHED_FIFO $prio (pausing 200 ms in every second):"; echo; "${probe[@]}" --rt-priority "$prio"; } \
      >>"$out/realtime_floor.md" 2>&1
  fi
  echo "the machine's floor (fjm-stall-probe, no hog, $period_us us periods):"
  cat "$out/realtime_floor.md"
fi
"$bin/memory/fjm-memory" --db "$T/rt.db" >"$T/memory.log" 2>&1 & pids+=($!)
for c in $cases; do
  rt=()
  [ "${c#*-}" = rt ] && rt=(--rt-priority "$prio")
  prt=("${rt[@]}"); crt=("${rt[@]}")
  # FJM_BENCH_PLANT_ARGS / FJM_BENCH_CONTROLLER_ARGS: more flags for the rt cases (e.g. --cpu 0)
  if [ "${c#*-}" = rt ]; then
    prt+=(${FJM_BENCH_PLANT_ARGS:-}); crt+=(${FJM_BENCH_CONTROLLER_ARGS:-})
  fi
  for i in $(seq 1 "$trials"); do
    if [ "${c%-*}" = hog ]; then
      taskset -c 1 sh -c 'while :; do :; done' & hog=$!
    fi
    "$bin/plant/fjm-plant" --scenario "$scen" --run-id "rt-$c-$i" --realtime "${prt[@]}" \
      --latency-histogram "$T/h-$c-$i.txt" >"$T/plant-$c-$i.log" 2>&1 & p=$!
    # A trial the controller cannot finish (it restarts the iteration after every plant timeout
    # or M1 abort) is given up after FJM_BENCH_TRIAL_S (40) s: its periods still count.
    timeout "${FJM_BENCH_TRIAL_S:-40}" "$bin/controller/fjm-controller" --scenario "$scen" --run-id "rt-$c-$i" --iterations 1 \
      --new-run "${crt[@]}" >/dev/null 2>"$T/ctl-$c-$i.log" &
    ctl=$!
    sleep 2
    if [ "$c" = hog-rt ] && [ "$i" = 1 ]; then  # the threads' policy (CLS FF = SCHED_FIFO) and CPU
      echo "threads of fjm-plant --rt-priority $prio (CLS, RTPRIO, CPU, name):"
      ps -L -o cls=,rtprio=,psr=,comm= -p "$p" | sort | uniq -c | sed 's/^/  /'
    fi
    wait "$ctl" || echo "  $c $i: controller exit $? (124: given up)"
    kill "$p"; wait "$p" 2>/dev/null || true
    if [ -n "$hog" ]; then kill "$hog"; wait "$hog" 2>/dev/null || true; hog=""; fi
    grep -ho "fjm-plant realtime: .*\|SCHED_FIFO refused.*\|memory not locked.*" "$T/plant-$c-$i.log" | head -2 | sed "s/^/  $c $i plant: /" || true
    grep -o "iteration 0 \(done\|aborted\|stopped\|realtime\): .*\|iteration 0 aborted by .*" \
      "$T/plant-$c-$i.log" | sed "s/^/  $c $i: /" || echo "  $c $i: no result"
  done
done
echo "load after: $(uptime)"

dt=$(sed -n 's/^  dt: *\([0-9.e-]*\).*/\1/p' "$scen" | head -1)
python3 "$top/tests/bench/bench_realtime_report.py" "$T" "$out" "$trials" "$cases" "$prio" "$dt"
python3 "$top/tests/bench/bench_realtime_plot.py" "$out/realtime_latency.dat" "$out/realtime_latency.png"
echo "wrote $out/realtime_latency.png, .md, .dat"
