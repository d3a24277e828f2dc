#!/usr/bin/env bash
# Draws every figure the documentation embeds into OUTDIR (default build/figures); with
# OUTDIR = deploy/figures it rewrites the committed ones:
#
#   architecture.png            graphviz (dot) from deploy/figures/architecture.dot
#   paper_m1_tracking.png       the paper's comparison (M1 kc = 0.07, M2 eta = 10, M3 robust;
#   paper_m1_error.png            7 iterations of 6 s each): fjm-sim --db into one learning
#   paper_m1_control.png          history, drawn by fjm-history plot; --services runs the
#   paper_m2_eta10_tracking.png   distributed demo instead (deploy/paper_figures.sh: the same
#   paper_m3_tracking.png         numbers bit for bit, three processes over DDS per method)
#   paper_J_comparison.png
#   realtime_latency_5khz.png   tests/bench/bench_realtime.sh at dt = 0.2 ms and dt = 1 ms:
#   realtime_latency_1khz.png     drawn again from the raw data of the last benchmark run
#                                 (build/bench_realtime_5khz/, build/bench_realtime_1khz/)
#   scale.png                   tests/bench/bench_scale.sh: drawn again from the last run's
#                                 build/bench_scale/scale.csv
#
# The benchmark figures need a benchmark run first (several minutes each on 2 cores, best on a
# quiet machine: the numbers measure the machine): `bash deploy/make_figures.sh --bench [OUTDIR]`
# runs them into build/ and then draws everything. Without --bench, a benchmark figure whose raw
# data is not in build/ is skipped with a message (the exit code stays 0). The benchmarks take
# their usual environment, e.g. FJM_DDS=cyclonedds FJM_BENCH_PLANT_ARGS="--cpu 0"
# FJM_BENCH_CONTROLLER_ARGS="--cpu 0" for the pinned Cyclone runs of the real-time figures.
#
#   bash deploy/make_figures.sh [--bench] [--services] [--skip-build] [OUTDIR]
# Environment: FJM_BUILD_DIR (default build), FJM_JOBS (build jobs).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
usage() { sed -n '2,26p' "$0" | sed 's/^# \{0,1\}//'; }
bench=0 services=0 skip_build=0 out=""
while [ $# -gt 0 ]; do
  case $1 in
    --bench) bench=1 ;;
    --services) services=1 ;;
    --skip-build) skip_build=1 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "make_figures: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) [ -z "$out" ] || { echo "make_figures: one OUTDIR only" >&2; exit 2; }; out=$1 ;;
  esac
  shift
done
build=${FJM_BUILD_DIR:-$top/build}
out=${out:-$build/figures}
mkdir -p "$out"
out=$(cd "$out" && pwd)
if [ $skip_build = 0 ]; then
  bash "$top/deploy/install-deps.sh" gnuplot-nox graphviz
  FJM_BUILD_DIR=$build bash "$top/deploy/build.sh" >/dev/null
fi
command -v gnuplot >/dev/null || { echo "make_figures: gnuplot not found: apt-get install gnuplot-nox" >&2; exit 1; }
bin=$build/services
work=$build/make_figures
rm -rf "$work"
mkdir -p "$work"
made=() skipped=()

# --- architecture (graphviz) ----------------------------------------------------------------
if command -v dot >/dev/null; then
  dot -Tpng -Gdpi=110 "$top/deploy/figures/architecture.dot" -o "$work/architecture.png"
  cp "$work/architecture.png" "$out/architecture.png"; made+=(architecture.png)
else
  skipped+=("architecture.png (no dot: apt-get install graphviz)")
fi

# --- the paper's comparison -----------------------------------------------------------------
runs=(paper-m1 paper-m2-eta10 paper-m3)
declare -A scenario=(
  [paper-m1]=$top/deploy/scenarios/paper_m1_kc0.07.yaml
  [paper-m2-eta10]=$top/deploy/scenarios/paper_m2_eta10.yaml
  [paper-m3]=$top/deploy/scenarios/paper_m3_robust.yaml
)
paper=$work/paper
if [ $services = 1 ]; then
  OUT=$paper FJM_SKIP_BUILD=1 FJM_BUILD_DIR=$build bash "$top/deploy/paper_figures.sh"
else
  mkdir -p "$paper"
  for run in "${runs[@]}"; do
    "$bin/sim/fjm-sim" "${scenario[$run]}" -q --db "$paper/paper.db" --run-id "$run" --new-run \
      >"$paper/$run.txt"
  done
  "$bin/history/fjm-history" --db "$paper/paper.db" plot "${runs[@]}" --out "$paper" >"$paper/plot.txt"
fi
# fjm-history's names (RUN_WHAT.png, J_comparison.png) -> the documentation's
for pair in paper-m1_tracking:paper_m1_tracking paper-m1_error:paper_m1_error \
            paper-m1_control:paper_m1_control paper-m2-eta10_tracking:paper_m2_eta10_tracking \
            paper-m3_tracking:paper_m3_tracking J_comparison:paper_J_comparison; do
  cp "$paper/${pair%%:*}.png" "$out/${pair#*:}.png"; made+=("${pair#*:}.png")
done

# --- benchmarks -----------------------------------------------------------------------------
if [ $bench = 1 ]; then
  FJM_BENCH_OUT=$build/bench_realtime_5khz bash "$top/tests/bench/bench_realtime.sh" "$build"
  FJM_BENCH_OUT=$build/bench_realtime_1khz FJM_BENCH_DT=0.001 bash "$top/tests/bench/bench_realtime.sh" "$build"
  bash "$top/tests/bench/bench_scale.sh" -b "$build" -o "$build/bench_scale"
fi
for rate in 5khz 1khz; do
  dat=$build/bench_realtime_$rate/realtime_latency.dat
  if [ -f "$dat" ]; then
    python3 "$top/tests/bench/bench_realtime_plot.py" "$dat" "$out/realtime_latency_$rate.png"
    made+=("realtime_latency_$rate.png")
  else
    skipped+=("realtime_latency_$rate.png (no $dat: run with --bench)")
  fi
done
if [ -f "$build/bench_scale/scale.csv" ]; then
  bash "$top/tests/bench/bench_scale.sh" -p -b "$build" -o "$build/bench_scale" >/dev/null
  cp "$build/bench_scale/scale.png" "$out/scale.png"; made+=(scale.png)
else
  skipped+=("scale.png (no $build/bench_scale/scale.csv: run with --bench)")
fi

echo "make_figures: in $out:"
for f in "${made[@]}"; do echo "  $f"; done
if [ ${#skipped[@]} -gt 0 ]; then
  echo "make_figures: not drawn:"
  for f in "${skipped[@]}"; do echo "  $f"; done
fi
