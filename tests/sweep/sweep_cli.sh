#!/usr/bin/env bash
# fjm-sweep against fjm-sim. No DDS.
#   - a 3 x 3 grid (plant.M x controller.kc) gives, per case and iteration, exactly fjm-sim's
#     numbers on that case's scenario, written independently of fjm-sweep (the base file with
#     the two lines edited): J, violated, abort_tick, delta_T, |theta_T|, max |e1| after Ts,
#     compared as text (both print the shortest round-trip decimal);
#   - the figures a scenario option adds to fjm-sim --json (plant.measurement: J_true, ...) are
#     CSV columns with fjm-sim's digits;
#   - Monte Carlo: the same seed gives the same CSV byte for byte with --jobs 1 and 3, another
#     seed other cases;
#   - bad keys, ranges, cases: exit 2 with one line on stderr, nothing on stdout, no CSV;
#   - a non-finite case: exit 1 after every output, status 'invalid' in the CSV;
#   - SIGINT: exit 130, the summary and CSV hold the iterations that ran;
#   - --plot: a PNG when gnuplot exists; FJM_GNUPLOT not an executable: exit 11 before running.
set -euo pipefail
: "${FJM_SRC:?}" "${FJM_SIM:?}" "${FJM_SWEEP:?}"
source "$FJM_SRC/tests/common/shell.sh"  # fail
T=$(mktemp -d "${TMPDIR:-/tmp}/fjm-sweep-test.XXXXXX")
trap 'rc=$?; [ $rc -eq 0 ] && rm -rf "$T" || echo "files kept in $T"; exit $rc' EXIT
SHORT=$FJM_SRC/deploy/scenarios/short_m1_T1.yaml

# The base: the short scenario with its nominal model written out (so that editing plant.M in
# the file, as below, changes the plant only, as fjm-sweep does).
sed 's/^reference:/model: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8}\nreference:/' "$SHORT" >"$T/base.yaml"
grep -q '^model:' "$T/base.yaml" || fail "no model line in the base"

# --- 3 x 3 grid == fjm-sim per case ----------------------------------------------------------
"$FJM_SWEEP" "$T/base.yaml" --vary plant.M=1.99:2.01:3 --vary controller.kc=0.01:0.05:3 \
  --iterations 2 --jobs 2 --csv "$T/grid.csv" >"$T/grid.out" 2>"$T/grid.err"
grep -q '^total: 9 cases, ' "$T/grid.out" || fail "no total line: $(cat "$T/grid.out")"
[ "$(grep -c . "$T/grid.out")" -eq 11 ] || fail "summary: expected header + 9 cases + total"
grep -q 'fjm-sweep: 9 cases (18 iterations) in ' "$T/grid.err" || fail "no final line on stderr: $(cat "$T/grid.err")"
[ "$(wc -l <"$T/grid.csv")" -eq 19 ] || fail "grid CSV: expected 1 + 9 x 2 lines"
head -1 "$T/grid.csv" | grep -qx 'case,plant.M,controller.kc,k,J,violated,abort_tick,delta_T,theta_T_norm,status,max_abs_e1_after_Ts' \
  || fail "grid CSV header: $(head -1 "$T/grid.csv")"
python3 "$FJM_SRC/tests/sweep/sweep_grid_vs_sim.py" "$T" "$FJM_SIM"
# --write-scenarios: the cases as files; the base's values give the base's canonical dump.
"$FJM_SWEEP" "$T/base.yaml" --vary plant.M=1.99:2.01:3 --write-scenarios "$T/cases" --iterations 1 -q >/dev/null
[ "$(ls "$T/cases" | wc -l)" -eq 3 ] || fail "--write-scenarios: expected 3 files"
python3 -c "import re,sys; sys.exit(0 if float(re.search(r'(?m)^  M: (.*)$', open(sys.argv[1]).read()).group(1)) == 2.01 else 1)" \
  "$T/cases/case_00002.yaml" || fail "case 2 does not hold plant.M = 2.01"
sed 's/^  M: 2.0 /  M: 2.01 /' "$T/base.yaml" >"$T/m201.yaml"
grep -q '^  M: 2.01 ' "$T/m201.yaml" || fail "could not edit plant.M"
"$FJM_SIM" "$T/cases/case_00002.yaml" --json --iterations 2 -q >"$T/c2.jsonl"
"$FJM_SIM" "$T/m201.yaml" --json --iterations 2 -q >"$T/m201.jsonl"
cmp -s "$T/c2.jsonl" "$T/m201.jsonl" || fail "the written case 2 runs differently from the base with plant.M = 2.01"
echo "ok: --write-scenarios"

# --- the figures a scenario option adds (plant.measurement: J_true, ...) are columns too ---------
SENS=$FJM_SRC/tests/services/short_m1_T1_sensors.yaml
"$FJM_SWEEP" "$SENS" --vary 'plant.measurement.noise_std[1]=0.0,2e-4' --iterations 2 -q --csv "$T/sens.csv" >/dev/null
sed 's/^    noise_std: .*/    noise_std: [0.0, 2e-4, 0.0, 1.0e-4]/' "$SENS" >"$T/sens1.yaml"
grep -q 'noise_std: \[0.0, 2e-4,' "$T/sens1.yaml" || fail "could not edit noise_std"
"$FJM_SIM" "$T/sens1.yaml" --json --iterations 2 -q >"$T/sens1.jsonl"
python3 "$FJM_SRC/tests/sweep/sweep_sensors_columns.py" "$T/sens.csv" "$T/sens1.jsonl"

# --- Monte Carlo: seeded, independent of --jobs ---------------------------------------------
mc() { "$FJM_SWEEP" "$T/base.yaml" --random 5 --spread plant.M,plant.K=1% --spread plant.initial_state[0]=0.01 \
         --iterations 2 -q "$@"; }
mc --seed 5 --jobs 1 --csv "$T/mc1.csv" >"$T/mc1.out"
mc --seed 5 --jobs 3 --csv "$T/mc3.csv" >"$T/mc3.out"
mc --seed 6 --jobs 2 --csv "$T/mc6.csv" >/dev/null
cmp -s "$T/mc1.csv" "$T/mc3.csv" || fail "--random: --jobs 1 and --jobs 3 differ"
cmp -s "$T/mc1.out" "$T/mc3.out" || fail "--random: the summaries differ"
cmp -s "$T/mc1.csv" "$T/mc6.csv" && fail "--random: seeds 5 and 6 gave the same cases"
[ "$(wc -l <"$T/mc1.csv")" -eq 11 ] || fail "--random CSV: expected 1 + 5 x 2 lines"
head -1 "$T/mc1.csv" | grep -q '^case,plant.M,plant.K,plant.initial_state\[0\],k,J,' || fail "--random CSV header"
python3 "$FJM_SRC/tests/sweep/sweep_random_ranges.py" "$T/mc1.csv"
echo "ok: --random reproducible with the seed, independent of --jobs, within the spread"

# --- bad input: one line, exit 2, before any case runs ----------------------------------------
bad() {  # bad EXPECTED_TEXT ARGS...
  local want=$1; shift
  set +e
  "$FJM_SWEEP" "$T/base.yaml" "$@" --csv "$T/bad.csv" >"$T/bad.out" 2>"$T/bad.err"
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$*: exit $rc, expected 2 ($(cat "$T/bad.err"))"
  [ "$(wc -l <"$T/bad.err")" -eq 1 ] || fail "$*: expected one line on stderr: $(cat "$T/bad.err")"
  grep -q '^fjm-sweep: error: ' "$T/bad.err" && grep -qF -- "$want" "$T/bad.err" || fail "$*: got '$(cat "$T/bad.err")', expected '$want'"
  [ ! -s "$T/bad.out" ] || fail "$*: something on stdout"
  [ ! -e "$T/bad.csv" ] || fail "$*: a CSV was written"
}
bad "--vary plant.Q=1:2:3: plant.Q: unknown scenario key" --vary plant.Q=1:2:3
bad "--vary controller.method=1:2:3: controller.method: not a number (the base has 'M1')" --vary controller.method=1:2:3
bad "plant.initial_state: a list of 4 numbers: name one, e.g. plant.initial_state[0]" --vary plant.initial_state=1:2:3
bad "plant.initial_state[7]: index out of range" --vary 'plant.initial_state[7]=1:2:3'
bad "--vary plant.M=2.2:1.8:3: START must be <= STOP" --vary plant.M=2.2:1.8:3
bad "--vary plant.M=1:2: expected START:STOP:COUNT" --vary plant.M=1:2
bad "COUNT 'x' must be an integer" --vary plant.M=1:2:x
bad "--vary plant.M: the key is given twice" --vary plant.M=1:2:3 --vary plant.M=1:2:3
bad "case 0 (plant.M=-1.0, controller.kc=0.05): plant.M: must be > 0 (got -1)" --vary plant.M=-1,2 --vary controller.kc=0.05,0.07
bad "case 1 (timing.Ts=1.0): timing.Ts: must be < T = 1 (got 1)" --vary timing.Ts=0.5,1.0
bad "--spread needs --random N" --spread plant.M=5%
bad "--random needs --spread" --random 3
bad "--spread plant.M=0%: the width must be > 0" --random 3 --spread plant.M=0%
bad "nothing to vary" --iterations 1
bad "--spread plant.M: the key is given twice (or also in --vary)" --vary plant.M=1.9,2.0 --random 2 --spread plant.M=1%
bad "--random: Value 0 not in range" --random 0 --spread plant.K=1%
echo "ok: bad keys, ranges and cases: one line, exit 2, nothing run"

# --- a non-finite case: exit 1 after every output ----------------------------------------------
set +e
"$FJM_SWEEP" "$T/base.yaml" --vary 'plant.initial_state[1]=0.0,1e308' --iterations 2 -q --csv "$T/nf.csv" >"$T/nf.out" 2>"$T/nf.err"
rc=$?
set -e
[ $rc -eq 1 ] || fail "non-finite case: exit $rc, expected 1"
grep -q "fjm-sweep: error: 1 of 2 cases invalid (case 1: iteration 0: non-finite numbers from tick 0" "$T/nf.err" \
  || fail "non-finite case: $(cat "$T/nf.err")"
grep -q '^1,1e+308,0,.*,invalid,' "$T/nf.csv" || fail "non-finite case: no invalid row: $(cat "$T/nf.csv")"
grep -q 'invalid@k0' "$T/nf.out" || fail "non-finite case: not in the summary"
grep -q '^total: 2 cases, .* 1 invalid' "$T/nf.out" || fail "non-finite case: total line"
echo "ok: a non-finite case is reported (CSV, summary) and exits 1"

# --- SIGINT: the outputs hold what ran, exit 130 ----------------------------------------------------
"$FJM_SWEEP" "$FJM_SRC/deploy/scenarios/paper_m1_kc0.07.yaml" --vary controller.kc=0.06:0.08:4 --iterations 200 \
  --jobs 2 --csv "$T/int.csv" >"$T/int.out" 2>"$T/int.err" &
pid=$!
wait_log "$T/int.err" "4 cases of" 30
sleep 0.3
kill -INT $pid
set +e
wait $pid
rc=$?
set -e
[ $rc -eq 130 ] || fail "SIGINT: exit $rc, expected 130 ($(cat "$T/int.err"))"
grep -q "fjm-sweep: error: interrupted: 0 of 4 cases finished" "$T/int.err" || fail "SIGINT: $(cat "$T/int.err")"
grep -q "interrupted@k\|not run" "$T/int.out" && grep -q "4 interrupted" "$T/int.out" || fail "SIGINT: summary $(cat "$T/int.out")"
rows=$(($(wc -l <"$T/int.csv") - 1))
[ $rows -ge 0 ] && [ $rows -lt 800 ] || fail "SIGINT: $rows CSV rows"
echo "ok: SIGINT ends the sweep with the iterations that ran in the CSV and summary (exit 130, $rows rows)"

# --- the figure ---------------------------------------------------------------------------------
set +e
FJM_GNUPLOT=/nonexistent/gnuplot "$FJM_SWEEP" "$T/base.yaml" --vary plant.M=1.99:2.01:3 --plot "$T/x.png" \
  --csv "$T/np.csv" >"$T/np.out" 2>"$T/np.err"
rc=$?
set -e
[ $rc -eq 11 ] || fail "gnuplot missing: exit $rc, expected 11"
grep -q "fjm-sweep: error: gnuplot not found" "$T/np.err" || fail "gnuplot missing: $(cat "$T/np.err")"
[ ! -e "$T/np.csv" ] || fail "gnuplot missing: the cases ran anyway"
if command -v gnuplot >/dev/null; then
  "$FJM_SWEEP" "$T/base.yaml" --vary plant.M=1.99:2.01:3 --vary controller.kc=0.01:0.05:3 --iterations 2 \
    -q --plot "$T/fig/heat.png" >/dev/null
  "$FJM_SWEEP" "$T/base.yaml" --random 4 --spread plant.M=1% --iterations 2 -q --plot "$T/fig/mc.png" >/dev/null
  for f in heat mc; do
    [ "$(head -c 8 "$T/fig/$f.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$f.png is not a PNG"
    [ -s "$T/fig/$f.gp" ] && [ -s "$T/fig/$f.dat" ] || fail "$f: no .gp / .dat kept"
  done
  grep -q 'boxxyerror' "$T/fig/heat.gp" || fail "2 grid keys: not a heat map"
  echo "ok: --plot wrote a heat map and a scatter"
else
  echo "skip: no gnuplot, --plot not drawn"
fi

"$FJM_SWEEP" --help >"$T/help.txt"
grep -q '^Examples:' "$T/help.txt" && grep -q -- '--spread plant.M,plant.K,plant.I=15%' "$T/help.txt" || fail "--help: no examples"
"$FJM_SWEEP" "$T/base.yaml" --list-keys | grep -qx 'controller.lambda\[1\] = 2.0' || fail "--list-keys"
echo "ok: --help, --list-keys"
