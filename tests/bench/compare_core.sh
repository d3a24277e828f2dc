#!/usr/bin/env bash
# The in-process speed of this build against another revision, both measured in one run (the
# machine's speed drifts from day to day, so only ratios taken side by side mean much).
# Builds REV's fjm-bench-core and fjm-sim (core only, FJM_BUILD_SERVICES=OFF, Release) in a git
# worktree in a temporary directory, then runs REV's and this build's binaries in turn, pinned to
# one CPU, ROUNDS times each:
#   BM_Tick/LAW          ns per tick (google-benchmark, --benchmark_min_time=1 per round)
#   fjm-sim SCENARIO     whole process (--json -q), wall time per run, start-up included
# and prints the medians, the ratio this/REV of the medians, and the load average before and
# after (what else ran). Outputs of fjm-sim are compared too: a difference is reported.
#
#   bash tests/bench/compare_core.sh [--rounds N] [--cpu C] [--law M1|M2|M3]
#        [--scenario FILE] [--build DIR] REV
# e.g. bash tests/bench/compare_core.sh a98a74a   (an older revision as the baseline)
set -euo pipefail
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; }
rounds=8 cpu=0 law=M1 build="" scenario="" rev=""
while [ $# -gt 0 ]; do
  case $1 in
    --rounds) rounds=$2; shift 2 ;;
    --cpu) cpu=$2; shift 2 ;;
    --law) law=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "compare_core.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) [ -z "$rev" ] || { echo "compare_core.sh: one REV only" >&2; exit 2; }; rev=$1; shift ;;
  esac
done
[ -n "$rev" ] || { usage >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${build:-$src/build}
scenario=${scenario:-$src/deploy/scenarios/paper_m1_kc0.07.yaml}
new_bench=$build/tests/bench/fjm-bench-core
new_sim=$build/services/sim/fjm-sim
for f in "$new_bench" "$new_sim"; do
  [ -x "$f" ] || { echo "compare_core.sh: $f not built (bash deploy/build.sh)" >&2; exit 2; }
done
git -C "$src" rev-parse --verify -q "$rev^{commit}" >/dev/null ||
  { echo "compare_core.sh: '$rev' is not a commit of $src" >&2; exit 2; }
T=$(mktemp -d "${TMPDIR:-/tmp}/fjm-compare.XXXXXX")
cleanup() { git -C "$src" worktree remove --force "$T/src" >/dev/null 2>&1 || true; rm -rf "$T"; }
trap cleanup EXIT

echo "compare_core: building $rev (core only) in $T ..." >&2
git -C "$src" worktree add -q --detach "$T/src" "$rev"
cmake -S "$T/src" -B "$T/build" -DCMAKE_BUILD_TYPE=Release -DFJM_BUILD_SERVICES=OFF \
  >"$T/cmake.log" 2>&1 || { tail -20 "$T/cmake.log" >&2; exit 1; }
make -C "$T/build" -j2 fjm-bench-core fjm-sim >"$T/make.log" 2>&1 ||
  { tail -20 "$T/make.log" >&2; exit 1; }
old_bench=$T/build/tests/bench/fjm-bench-core
old_sim=$T/build/services/sim/fjm-sim

"$old_sim" "$scenario" --json -q >"$T/old.jsonl"
"$new_sim" "$scenario" --json -q >"$T/new.jsonl"
same="identical"
cmp -s "$T/old.jsonl" "$T/new.jsonl" || same="different (expected where REV's numerics differ)"
# the ticks of the run, from fjm-sim's progress lines ("iteration K/N done in S s (TICKS ticks)")
ticks=$("$new_sim" "$scenario" --json 2>&1 >/dev/null | sed -n 's/.*(\([0-9]*\) ticks)$/\1/p' |
  awk '{ n += $1 } END { print n + 0 }')

# This shell and all it starts run on CPU $cpu; the wall clock is bash's own ($EPOCHREALTIME, no
# process), so a run's time is its fork, exec, start-up, work and exit.
taskset -pc "$cpu" $$ >/dev/null
bench_ns() { "$1" --benchmark_filter="BM_Tick/$law" --benchmark_min_time=1 2>/dev/null |
  grep -o 'ns_per_tick=[0-9.]*' | head -1 | cut -d= -f2; }
wall_ms() {
  local t0 t1
  t0=$EPOCHREALTIME; "$1" "$scenario" --json -q >/dev/null; t1=$EPOCHREALTIME
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f\n", (b - a) * 1e3 }'
}
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
: >"$T/runs"
for r in $(seq "$rounds"); do
  echo "compare_core: round $r/$rounds" >&2
  echo "bench old $(bench_ns "$old_bench")" >>"$T/runs"
  echo "bench new $(bench_ns "$new_bench")" >>"$T/runs"
  for _ in 1 2 3; do
    echo "sim old $(wall_ms "$old_sim")" >>"$T/runs"
    echo "sim new $(wall_ms "$new_sim")" >>"$T/runs"
  done
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
median() { awk -v k="$1" -v w="$2" '$1 == k && $2 == w { print $3 }' "$T/runs" | sort -g |
  awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
bo=$(median bench old) bn=$(median bench new) so=$(median sim old) sn=$(median sim new)
awk -v rev="$rev" -v cpu="$cpu" -v law="$law" -v rounds="$rounds" -v sc="$(basename "$scenario")" \
    -v ticks="$ticks" -v bo="$bo" -v bn="$bn" -v so="$so" -v sn="$sn" 'BEGIN {
  printf "%-46s %12s %12s %8s\n", "measure (CPU " cpu ", medians)", rev, "this build", "ratio"
  printf "%-46s %12.1f %12.1f %8.3f\n", "BM_Tick/" law " ns/tick (" rounds " runs each)", bo, bn, bn / bo
  printf "%-46s %12.1f %12.1f %8.3f\n", "fjm-sim " sc " ms (" 3 * rounds " each)", so, sn, sn / so
  if (ticks > 0)
    printf "%-46s %12.1f %12.1f\n", "  = ns per tick over " ticks " ticks", so * 1e6 / ticks, sn * 1e6 / ticks
}'
echo "fjm-sim --json outputs of the two: $same"
echo "load average before $load_before, after $load_after (what else ran)"
