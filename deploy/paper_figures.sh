#!/usr/bin/env bash
# The paper's comparison, distributed, and its figures, in one command from a fresh clone:
# installs the packages (deploy/install-deps.sh), builds (deploy/build.sh), starts one learning
# memory and runs the three methods one after the other, each with its own plant and controller
# (three processes over DDS on this host) into one SQLite file:
#   paper-m1        M1, the proposed error-tracking AILC, kc = 0.07  (paper_m1_kc0.07.yaml)
#   paper-m2-eta10  M2, fuzzy AILC without constraint, eta = 10      (paper_m2_eta10.yaml)
#   paper-m3        M3, robust AILC                                  (paper_m3_robust.yaml)
# (7 iterations of 6 s at dt = 0.2 ms each), then draws with fjm-history plot into $OUT:
#   J_comparison.svg/.png            J_k against k for the three methods, kc = 0.07 (Figs. 6, 10)
#   RUN_tracking.svg/.png            x1, y_d and the band y_d + e_r -/+ kc, first/last iteration
#                                    (Figs. 2, 3, 7, 8)
#   RUN_control.svg/.png             sat(u), first/last iteration (Fig. 4)
#   RUN_error.svg/.png               e1 and e_r, first/last iteration (Figs. 5, 9)
# plus the CSV data and gnuplot scripts of every figure, RUN.jsonl (the per-iteration figures,
# as fjm-sim --json) and the service logs (logs/).
#
#   bash deploy/paper_figures.sh
# Environment: OUT (default ${FJM_BUILD_DIR:-build}/paper_figures), FJM_DB (default $OUT/paper.db; an existing file is
# kept: earlier runs of the same ids are archived, see fjm-controller --new-run), FJM_DOMAIN
# (default 43), FJM_SKIP_BUILD=1 to use an existing build in ${FJM_BUILD_DIR:-build}.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
t_start=$EPOCHREALTIME
if [ "${FJM_SKIP_BUILD:-0}" != 1 ]; then
  bash "$top/deploy/install-deps.sh" gnuplot-nox
  bash "$top/deploy/build.sh" >/dev/null
fi
t_built=$EPOCHREALTIME
bin=${FJM_BUILD_DIR:-$top/build}/services
for exe in memory/fjm-memory plant/fjm-plant controller/fjm-controller history/fjm-history; do
  [ -x "$bin/$exe" ] || { echo "paper_figures: $bin/$exe is missing (build first, or unset FJM_SKIP_BUILD)" >&2; exit 1; }
done
command -v gnuplot >/dev/null || { echo "paper_figures: gnuplot not found: apt-get install gnuplot-nox" >&2; exit 1; }

out=${OUT:-${FJM_BUILD_DIR:-$top/build}/paper_figures}
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)
db=${FJM_DB:-$out/paper.db}
export FJM_DOMAIN=${FJM_DOMAIN:-43}
logs=$out/logs
scen=$top/deploy/scenarios
runs=(paper-m1 paper-m2-eta10 paper-m3)
declare -A scenario=(
  [paper-m1]=$scen/paper_m1_kc0.07.yaml
  [paper-m2-eta10]=$scen/paper_m2_eta10.yaml
  [paper-m3]=$scen/paper_m3_robust.yaml
)

mem_pid=""
plant_pid=""
# Services stop on SIGTERM (the memory closes the file; Fast DDS removes its shared memory).
stop_pid() {
  local p=$1 i
  kill -TERM "$p" 2>/dev/null || return 0
  for i in $(seq 200); do kill -0 "$p" 2>/dev/null || break; sleep 0.05; done
  kill -KILL "$p" 2>/dev/null || true
  wait "$p" 2>/dev/null || true
}
cleanup() {
  [ -z "$plant_pid" ] || stop_pid "$plant_pid"
  [ -z "$mem_pid" ] || stop_pid "$mem_pid"
}
trap cleanup EXIT
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

echo "fjm-ailc paper figures: domain $FJM_DOMAIN, history $db, figures $out"
"$bin/memory/fjm-memory" --db "$db" >"$logs/memory.log" 2>&1 &
mem_pid=$!
declare -A took
for run in "${runs[@]}"; do
  sc=${scenario[$run]}
  echo
  echo "== $run: $(basename "$sc")"
  t0=$EPOCHREALTIME
  "$bin/plant/fjm-plant" --scenario "$sc" --run-id "$run" >"$logs/$run.plant.log" 2>&1 &
  plant_pid=$!
  rc=0
  "$bin/controller/fjm-controller" --scenario "$sc" --run-id "$run" --new-run \
    2>"$logs/$run.controller.log" || rc=$?
  stop_pid "$plant_pid"
  plant_pid=""
  if [ $rc -ne 0 ]; then
    echo "paper_figures: fjm-controller of $run failed (exit $rc):" >&2
    tail -5 "$logs/$run.controller.log" >&2
    exit $rc
  fi
  took[$run]=$(secs "$t0" "$EPOCHREALTIME")
  echo "   ($run: ${took[$run]} s wall time)"
done
# Close the file cleanly before reading it.
stop_pid "$mem_pid"
mem_pid=""
t_runs=$EPOCHREALTIME

hist=("$bin/history/fjm-history" --db "$db")
echo
"${hist[@]}" runs
for run in "${runs[@]}"; do "${hist[@]}" iterations "$run" --json >"$out/$run.jsonl"; done
"${hist[@]}" plot "${runs[@]}" --out "$out" >"$logs/plot.txt"
t_end=$EPOCHREALTIME

echo
echo "figures in $out:"
echo "  J_comparison.png"
for run in "${runs[@]}"; do echo "  ${run}_tracking.png  ${run}_control.png  ${run}_error.png"; done
echo "  (each also as .svg, with its CSV data and gnuplot script; per-iteration figures in RUN.jsonl)"
echo
echo "timing: build $(secs "$t_start" "$t_built") s; runs $(secs "$t_built" "$t_runs") s" \
     "($(for r in "${runs[@]}"; do printf '%s %s s, ' "$r" "${took[$r]}"; done | sed 's/, $//'));" \
     "figures $(secs "$t_runs" "$t_end") s; total $(secs "$t_start" "$t_end") s"
