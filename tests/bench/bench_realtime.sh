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
# Writes the table and the histograms into FJM_BENCH_OUT (default deploy/figures):
#   realtime_latency.md (the table), realtime_latency.png (the histograms, gnuplot),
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
out=${FJM_BENCH_OUT:-$top/deploy/figures}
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
python3 - "$T" "$out" "$trials" "$cases" "$prio" "$dt" <<'PY'
import json, re, sys, glob
T, out, trials, cases, prio, dt = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4].split(), sys.argv[5], float(sys.argv[6])
rate, budget = f"{1 / dt / 1000:g} kHz", round(dt * 1e6)
def quantile(h, n, q):
    want = max(1, int(q * n + 0.999999)); seen = 0
    for us in sorted(h):
        seen += h[us]
        if seen >= want: return us + 1 if us < 4999 else ">= 5000"
    return None
rows, hists = [], {}
for c in cases:
    late, ticks, h, mx, per, aborted = 0, 0, {}, 0.0, [], 0
    for i in range(1, trials + 1):
        log = open(f"{T}/plant-{c}-{i}.log").read()
        # every attempt of the trial (the controller restarts an aborted one)
        ms = re.findall(r"iteration 0 realtime: (\d+) periods, (\d+) late commands \(([0-9.]+)%\).*?max (\d+) us", log)
        if not ms:
            per.append(None); continue
        done = "iteration 0 done" in log
        aborted += not done
        p, l = sum(int(m[0]) for m in ms), sum(int(m[1]) for m in ms)
        late += l; ticks += p
        per.append(f"{100.0 * l / max(p, 1):.2f} %" + ("" if done and len(ms) == 1 else f" ({len(ms)} attempts{'' if done else ', none complete'})"))
        mx = max(mx, max(float(m[3]) for m in ms))
        for line in open(f"{T}/h-{c}-{i}.txt"):
            us, n = map(int, line.split()); h[us] = h.get(us, 0) + n
    n = sum(h.values()); hists[c] = h
    r = {"bench": "realtime", "case": c, "trials": trials, "aborted_trials": aborted, "ticks": ticks, "late": late,
         "late_percent": round(100.0 * late / ticks, 4) if ticks else None, "late_percent_per_trial": per,
         "latency_us": {"p50": quantile(h, n, .5), "p99": quantile(h, n, .99),
                        "p99.9": quantile(h, n, .999), "max": mx}}
    rows.append(r); print(json.dumps(r))
with open(f"{out}/realtime_latency.md", "w") as f:
    f.write("| case | late commands (periods run) | late per trial | latency p50 | p99 | p99.9 | max |\n")
    f.write("|---|---|---|---|---|---|---|\n")
    for r in rows:
        l = r["latency_us"]
        f.write(f"| {r['case']} | {r['late']} of {r['ticks']} ({r['late_percent']} %) | {', '.join(str(p) for p in r['late_percent_per_trial'])} "
                f"| {l['p50']} us | {l['p99']} us | {l['p99.9']} us | {l['max']:.0f} us |\n")
print(open(f"{out}/realtime_latency.md").read())
top = max([max(h) for h in hists.values() if h] + [250])
with open(f"{out}/realtime_latency.dat", "w") as f:
    f.write("# us " + " ".join(cases) + "\n")
    for us in range(0, min(top, 4999) + 1):
        f.write(f"{us} " + " ".join(str(hists[c].get(us, 0)) for c in cases) + "\n")
labels = {"quiet-normal": "no hog, normal scheduling", "quiet-rt": f"no hog, --rt-priority {prio}",
          "hog-normal": "CPU hog on CPU 1, normal scheduling", "hog-rt": f"CPU hog on CPU 1, --rt-priority {prio}"}
plots = ", ".join(f"'{out}/realtime_latency.dat' using 1:($${k + 2}>0?$${k + 2}:NaN) with steps lw 2 title '{labels.get(c, c)}'"
                  .replace("$$", "$") for k, c in enumerate(cases))
open(f"{T}/plot.gp", "w").write(f"""set terminal pngcairo size 1000,560 font ',11'
set output '{out}/realtime_latency.png'
set title 'fjm-plant --realtime at {rate}: command latency, {trials} x 6 s per case (paper M1)'
set xlabel 'command latency: period start (state i written) to command i received [us], 1 us bins'
set ylabel 'periods'
set logscale y
set logscale x
set xrange [10:{max(top + 50, 1.5 * budget)}]
set grid
set arrow from {budget}, graph 0 to {budget}, graph 1 nohead dt 2 lc rgb 'red'
set label 'deadline (next period, {budget} us)' at {budget * 1.03}, graph 0.95 tc rgb 'red'
plot {plots}
""")
PY
gnuplot "$T/plot.gp" && echo "wrote $out/realtime_latency.png, .md, .dat"
