#!/usr/bin/env bash
# Scale benchmark (not a test: it measures and reports; it exits 1 when a pair's JSON differs
# from fjm-sim, a controller fails, or pairs did not finish within the time limit: the row is
# still written, marked "stopped"). N independent robots -- N fjm-plant + fjm-controller pairs,
# each pair with its own --run-id and its own scenario -- on one DDS domain with one fjm-memory
# (one SQLite file), for each N of the list, one N after the other, in one run:
#
#   bash tests/bench/bench_scale.sh [-b BUILD_DIR] [-o OUT_DIR] [-s SCENARIO] [-i ITERATIONS] [N_LIST]
#
#   N_LIST      e.g. "1 2 4 8" (default) or 1,2,4,8
#   SCENARIO    default deploy/scenarios/short_m1_T1.yaml: the paper's M1 (kc = 0.07) with T = 1 s
#               (5001 ticks) instead of 6 s, for speed; e.g. -s deploy/scenarios/paper_m1_kc0.07.yaml
#               for the paper's 30 001-tick iterations. Pair i runs the scenario with x(0)[0]
#               raised by 0.002 i (kc and everything else unchanged), so the N pairs' JSON lines
#               differ and a sample of another pair taken for one's own would show.
#   ITERATIONS  iterations per pair (default: the scenario's)
#   OUT_DIR     default build/bench_scale: scale.csv, scale.md (table), scale.png (gnuplot), and
#               per N the logs, databases and JSON lines (N<k>/).
#   -p          only draw OUT_DIR/scale.png again from OUT_DIR/scale.csv
#
# Measured per N (one row of scale.csv / scale.md):
#   - per-pair lockstep tick: an iteration's wall time (the controller's, stored with the
#     iteration) / its ticks; median and max over every iteration of every pair (a per-tick p99
#     needs per-tick times, which the services do not record);
#   - throughput: the sum over pairs of ticks / (sum of that pair's iteration walls), and all
#     ticks / the makespan (first process started to last controller done: discovery, resume
#     requests and commits included);
#   - commit latency, defined at the controller: from the end of the trial (the controller
#     publishing the summary and the learning chunks) to the LearningCommitted it receives
#     ("iteration k committed ... in X ms after the trial"); and the memory's own SQLite
#     commit (transaction and COMMIT: "commit X ms" of its log) and its time from the summary's
#     arrival to the commit (its debug log);
#   - start-up: from the launch to a pair's first trial start (discovery + resume request);
#   - CPU seconds of every process (getrusage of the children: plants, controllers, memory) and
#     their share of the machine's cores over the makespan; the load average before and after;
#   - the foreign samples each plant and controller ignored (samples of other runs: every
#     reader of a lockstep topic receives every pair's samples);
#   - with root (unshare -n): the whole run in its own network namespace, loopback only, so the
#     kernel's UDP counters count only this benchmark: datagrams to the RTPS metatraffic ports
#     (even ports: discovery, builtin endpoints) and to the user-data ports (odd), per tick (the
#     RTPS default port mapping, which the Fast DDS profiles keep; a vendor that picks other
#     unicast ports, e.g. Cyclone without participant indices, splits them wrongly), and
#     receive-buffer drops (Udp RcvbufErrors; and the sockets of the memory and the plants);
#   - the trials restarted (the controller's "aborting the trial" after a plant timeout).
#
# Environment passed through to the services: FJM_DOMAIN (default 20 + pid % 60), FJM_QOS_PROFILE
# (default deploy/qos/fjm_fastdds_profiles.xml), FJM_DDS (vendor: given as --dds to every service
# when the services have that flag; without it the build's services speak Fast DDS only and the
# value is recorded but has no effect), FJM_SCALE_NETNS=0 (do not use a network namespace),
# FJM_SCALE_TIMEOUT (seconds per N before the controllers still running are stopped and the row
# is marked "stopped"; default (60 + 30 N) s per 15 003 ticks of a pair's run, at least that).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$top/build
out=
scen=$top/deploy/scenarios/short_m1_T1.yaml
iters=
plot_only=
while getopts "b:o:s:i:ph" opt; do
  case $opt in
    p) plot_only=1 ;;
    b) build=$(cd "$OPTARG" && pwd) ;;
    o) out=$OPTARG ;;
    s) scen=$(cd "$(dirname "$OPTARG")" && pwd)/$(basename "$OPTARG") ;;
    i) iters=$OPTARG ;;
    *) sed -n '2,40p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
nlist=${*:-1 2 4 8}
nlist=${nlist//,/ }
out=${out:-$build/bench_scale}
mkdir -p "$out"
out=$(cd "$out" && pwd)
export FJM_DOMAIN=${FJM_DOMAIN:-$((20 + $$ % 60))}
export FJM_QOS_PROFILE=${FJM_QOS_PROFILE:-$top/deploy/qos/fjm_fastdds_profiles.xml}
export FJM_DDS=${FJM_DDS:-}
bin=$build/services
for b in sim/fjm-sim memory/fjm-memory plant/fjm-plant controller/fjm-controller; do
  [ -x "$bin/$b" ] || { echo "bench_scale: $bin/$b is not built" >&2; exit 2; }
done

run() {
  python3 "$top/tests/bench/bench_scale_run.py" "$bin" "$out" "$scen" "$iters" "$nlist"
}

rc=0
if [ -n "$plot_only" ]; then
  :
elif [ "${FJM_SCALE_NETNS:-1}" = 1 ] && [ -z "${FJM_SCALE_IN_NETNS:-}" ] && [ "$(id -u)" = 0 ] &&
   command -v unshare >/dev/null && unshare -n true 2>/dev/null; then
  # Our own network namespace (loopback only): nothing of other DDS users on this host is seen
  # or counted, and the UDP counters count this benchmark alone.
  export FJM_SCALE_IN_NETNS=1
  export -f run
  export top bin out scen iters nlist
  unshare -n bash -c 'set -euo pipefail; ip link set lo up; run' || rc=$?
else
  run || rc=$?
fi

maxn=$(awk -F, 'NR > 1 && $1 > m { m = $1 } END { print m + 0 }' "$out/scale.csv")
# The plot: per-pair tick time and commit latency (left), throughput and CPU (right) against N.
gnuplot <<EOF
set terminal pngcairo size 1200,480 font ",10" noenhanced
set output "$out/scale.png"
set datafile separator ","
set key autotitle columnhead
set multiplot layout 1,2 title "fjm-ailc: N robots (plant + controller pairs) on one domain, one memory ($(basename "$scen"), $(nproc) cores)"
set xlabel "N (pairs)"
set logscale x 2
set xrange [0.8:$((maxn * 4 / 3 + 1))]
set xtics (1, 2, 4, 8, 16, 32, 64)
set grid
set key top left
set ylabel "per-pair lockstep tick [us]"
set y2label "commit latency [ms]"
set y2tics
set ytics nomirror
col(n) = column(n)
plot "$out/scale.csv" using 1:(column("tick_us_median")) with linespoints lw 2 title "tick, median over iterations", \
     "" using 1:(column("tick_us_max")) with linespoints dt 2 title "tick, slowest iteration", \
     "" using 1:(column("commit_ms_median")) axes x1y2 with linespoints lw 2 title "commit latency (controller), median", \
     "" using 1:(column("sqlite_commit_ms_median")) axes x1y2 with linespoints dt 3 title "SQLite transaction, median"
unset y2label
unset y2tics
set ytics mirror
set ylabel "ticks per second"
set y2label "CPU [us per tick, all processes]"
set y2tics
set ytics nomirror
plot "$out/scale.csv" using 1:(column("total_ticks_per_s")) with linespoints lw 2 title "all pairs: ticks/s (sum over pairs)", \
     "" using 1:(column("pair_ticks_per_s_median")) with linespoints title "one pair: ticks/s (median)", \
     "" using 1:(column("cpu_us_per_tick")) axes x1y2 with linespoints dt 2 lw 2 title "CPU per tick (all processes)"
unset multiplot
EOF
echo "bench_scale: $out/scale.csv, $out/scale.md, $out/scale.png"
exit $rc
