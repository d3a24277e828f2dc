#!/usr/bin/env bash
# fjm-history against a database recorded by fjm-sim --db (no DDS, no service: runs with
# FJM_BUILD_SERVICES=OFF):
#   - `iterations --json` equals fjm-sim --json byte for byte;
#   - `export --what trace` of every iteration, concatenated, equals fjm-sim --trace byte for byte
#     (same header, same rows: both come from FJM_TRACKING_FIELDS), and iterations.trace_rows
#     counts the stored rows (every 10th tick and the last);
#   - export learning (n + 1 rows, last row = delta_T / theta_T), plot, runs (created_by);
#   - resume: --iterations 2, then the rest, gives the same rows and checksums as one run; another
#     scenario under the same run id is refused (exit 3);
#   - the schema-version-1 fixture: fjm-history reads it as it is (iterations --json ==
#     fixture.jsonl, bytes unchanged); fjm-sim --db upgrades it (stderr says so) and then records
#     the same scenarios as the distributed runs stored there (results within 1e-9: those used the
#     C library's exp, sin, tanh; trace ticks equal; also the aborted one) and the same bits
#     (checksums, trace rows) as a fresh file; a trace ends with the abort tick;
#   - errors: one line on stderr and the table's exit code (6 no file, 7 not fjm, 8 newer schema,
#     9 unknown run, 10 unknown iteration, 11 gnuplot, 2 usage, 1 other).
FJM_BIN=${FJM_BIN:-.} FJM_SRC=${FJM_SRC:?}
source "$FJM_SRC/tests/services/lib.sh"
SIM=${FJM_SIM:-$FJM_BIN/sim/fjm-sim}
HIST=${FJM_HISTORY:-$FJM_BIN/history/fjm-history}
[ -x "$SIM" ] || fail "no fjm-sim at $SIM"
[ -x "$HIST" ] || fail "no fjm-history at $HIST"
command -v python3 >/dev/null || fail "python3 is needed"
FIX=$FJM_SRC/tests/fixtures/history_v1
DB=$T/sim.db
RUN=simrun
source "$FJM_SRC/tests/history/lib_history.sh"  # rsql, h, ok, expect
sums() { rsql "$1" "SELECT iteration || ' ' || checksum FROM iterations WHERE run_id = '$2' ORDER BY iteration"; }

# --- record, then read ---------------------------------------------------------------------
"$SIM" "$SHORT" --json -q --db "$DB" --run-id "$RUN" --trace "$T/sim_trace.csv" >"$T/sim.jsonl" \
  || fail "fjm-sim --db: exit $?"
[ "$(wc -l <"$T/sim.jsonl")" -eq 3 ] || fail "expected 3 JSON lines from fjm-sim"
"$SIM" "$SHORT" --json -q >"$T/plain.jsonl"
cmp "$T/plain.jsonl" "$T/sim.jsonl" || fail "fjm-sim --db changed the JSON lines"
[ "$(rsql "$DB" "SELECT value FROM meta WHERE key = 'schema_version'")" = 3 ] || fail "schema version"
[ "$(rsql "$DB" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check"

SHA=$(sha256sum "$DB" | cut -d' ' -f1)

ok iterations "$RUN" --json
cmp "$T/sim.jsonl" "$T/out" || { diff "$T/sim.jsonl" "$T/out" | head; fail "iterations --json != fjm-sim --json"; }
ok runs
grep -Eq "^$RUN +M1 +short-m1-T1 +3/3 " "$T/out" || { cat "$T/out"; fail "runs: no line for $RUN"; }
ok runs --json
python3 "$FJM_SRC/tests/sim/history_sim_runs.py" "$T/out" || fail "runs --json"
note "ok: fjm-sim --db, then fjm-history iterations --json == fjm-sim --json, runs"

# --- the trace: one format, the same rows ---------------------------------------------------------
HEAD="iteration,tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat"
[ "$(head -1 "$T/sim_trace.csv")" = "$HEAD" ] || fail "fjm-sim --trace header: $(head -1 "$T/sim_trace.csv")"
{
  for k in 0 1 2; do
    ok export "$RUN" --iteration $k --what trace
    [ "$(head -1 "$T/out")" = "$HEAD" ] || fail "export header: $(head -1 "$T/out")"
    [ $k -eq 0 ] && head -1 "$T/out"
    tail -n +2 "$T/out"
    rows=$(rsql "$DB" "SELECT trace_rows FROM iterations WHERE run_id = '$RUN' AND iteration = $k")
    [ "$rows" = 501 ] || fail "iteration $k: trace_rows $rows, expected 501 (ticks 0, 10, ..., 5000)"
    [ "$(rsql "$DB" "SELECT count(*) FROM traces WHERE run_id = '$RUN' AND iteration = $k")" = "$rows" ] \
      || fail "iteration $k: trace_rows != stored rows"
  done
} >"$T/exported.csv"
cmp "$T/sim_trace.csv" "$T/exported.csv" || { diff "$T/sim_trace.csv" "$T/exported.csv" | head; fail "fjm-sim --trace != fjm-history export --what trace"; }
note "ok: fjm-sim --trace == fjm-history export --what trace (header and $(($(wc -l <"$T/exported.csv") - 1)) rows)"

# --- learning export, plot ------------------------------------------------------------------------
ok export "$RUN" -k last --what learning --csv "$T/last.csv"
python3 "$FJM_SRC/tests/sim/history_sim_learning.py" "$T/last.csv" "$T/sim.jsonl" || fail "learning CSV"
if command -v gnuplot >/dev/null; then
  ok plot "$RUN" --out "$T/fig"
  for f in ${RUN}_tracking ${RUN}_control ${RUN}_error J_comparison; do
    for ext in svg png; do [ -s "$T/fig/$f.$ext" ] || fail "plot: $f.$ext missing or empty"; done
  done
  cmp <(tail -n +2 "$T/fig/${RUN}_trace_k0.csv") <(grep '^0,' "$T/sim_trace.csv") \
    || fail "plot's trace data differs from the trace"
  note "ok: plot wrote 4 figures (svg, png)"
else
  note "SKIP plot figures: gnuplot is not installed"
fi
FJM_GNUPLOT=$T/no-gnuplot h plot "$RUN" --out "$T/fig2"
[ $RC -eq 11 ] || fail "plot without gnuplot: exit $RC, expected 11"

# --- resume --------------------------------------------------------------------------------------
R=$T/resume.db
"$SIM" "$SHORT" --json -q --db "$R" --run-id "$RUN" --iterations 2 >"$T/r1.jsonl" || fail "resume part 1"
"$SIM" "$SHORT" --json --db "$R" --run-id "$RUN" >"$T/r2.jsonl" 2>"$T/r2.err" || fail "resume part 2"
grep -q "resumed after iteration 1" "$T/r2.err" || fail "resume: $(cat "$T/r2.err")"
cat "$T/r1.jsonl" "$T/r2.jsonl" | cmp - "$T/sim.jsonl" || fail "resumed JSON lines != one run"
[ "$(sums "$R" "$RUN")" = "$(sums "$DB" "$RUN")" ] || fail "resumed checksums != one run"
rc=0
"$SIM" "$FIX/fixture.yaml" -q --db "$R" --run-id "$RUN" >/dev/null 2>"$T/refused.err" || rc=$?
[ $rc -eq 3 ] && [ "$(wc -l <"$T/refused.err")" -eq 1 ] && grep -q "use --new-run or another --run-id" "$T/refused.err" \
  || fail "another scenario under the same run id: exit $rc: $(cat "$T/refused.err")"
"$SIM" "$FIX/fixture.yaml" -q --db "$R" --run-id "$RUN" --new-run >/dev/null 2>&1 || fail "--new-run"
[ "$(rsql "$R" "SELECT count(*) FROM runs WHERE archived_from = '$RUN'")" = 1 ] || fail "--new-run archived nothing"
note "ok: resume == one run (JSON and checksums), another scenario refused (3), --new-run archives"

# --- the schema-version-1 fixture ------------------------------------------------------------------
V1=$T/v1.db
cp "$FIX/history_v1.db" "$V1"
VSHA=$(sha256sum "$V1" | cut -d' ' -f1)
"$HIST" --db "$V1" iterations fixture --json >"$T/v1.jsonl" 2>"$T/v1.err" || fail "v1 read: $(cat "$T/v1.err")"
cmp "$FIX/fixture.jsonl" "$T/v1.jsonl" || fail "v1: iterations --json != fixture.jsonl"
"$HIST" --db "$V1" iterations fixture-abort --json | cmp - "$FIX/fixture-abort.jsonl" || fail "v1: fixture-abort"
"$HIST" --db "$V1" export fixture -k 2 --what trace >/dev/null || fail "v1: export trace"
[ "$(sha256sum "$V1" | cut -d' ' -f1)" = "$VSHA" ] || fail "fjm-history changed the version-1 file"
[ "$(rsql "$V1" "SELECT value FROM meta WHERE key = 'schema_version'")" = 1 ] || fail "v1 is no longer v1"
# fjm-sim --db upgrades it, then records the same scenario. The stored runs were computed with the
# C library's exp, sin and tanh (code of 9b09b33); today's core has its own (fjm/core/fastmath.hpp), so
# the numbers agree to 1.6e-15 relative, not in every bit: close_jsonl compares them (violated and
# abort_tick exactly), and the bits are compared with a fresh version-3 file written by this code.
close_jsonl() {  # close_jsonl A B: same lines, same keys, integers/booleans equal, reals within 1e-9
  python3 "$FJM_SRC/tests/sim/close_jsonl.py" "$1" "$2" || fail "$1 and $2 differ beyond 1e-9: see above"
}
"$SIM" "$FIX/fixture.yaml" --json --db "$V1" --run-id again >"$T/again.jsonl" 2>"$T/again.err" || fail "fjm-sim on v1"
grep -q "upgraded from schema version 1 to 3" "$T/again.err" || fail "no upgrade message: $(cat "$T/again.err")"
[ "$(rsql "$V1" "SELECT value FROM meta WHERE key = 'schema_version'")" = 3 ] || fail "not upgraded"
[ "$(rsql "$V1" 'PRAGMA integrity_check')" = ok ] || fail "upgraded v1: integrity_check"
close_jsonl "$FIX/fixture.jsonl" "$T/again.jsonl"
"$HIST" --db "$V1" iterations fixture --json | cmp - "$FIX/fixture.jsonl" || fail "upgraded: iterations --json != fixture.jsonl"
F3=$T/fresh3.db  # the same scenarios in a new file: the upgraded file must record the same bits
"$SIM" "$FIX/fixture.yaml" --json -q --db "$F3" --run-id again | cmp - "$T/again.jsonl" || fail "fresh file: JSON != upgraded file's"
[ "$(sums "$V1" again)" = "$(sums "$F3" again)" ] || fail "upgraded file's checksums != a fresh file's: $(sums "$V1" again) / $(sums "$F3" again)"
for k in 0 1 2; do  # the trace rows: the same ticks as the distributed run's, the same bits as a fresh file's
  cmp <("$HIST" --db "$V1" export again -k $k --what trace) <("$HIST" --db "$F3" export again -k $k --what trace) \
    || fail "iteration $k: the upgraded file's trace != a fresh file's"
  cmp <("$HIST" --db "$V1" export fixture -k $k --what trace | cut -d, -f1-2) <("$HIST" --db "$V1" export again -k $k --what trace | cut -d, -f1-2) \
    || fail "iteration $k: fjm-sim --db trace ticks != the distributed run's"
done
# An aborted run: the trace ends with the abort tick, also when it is not a multiple of
# --trace-every (7 here: ticks 0, 7, 14 and the abort tick 20).
"$SIM" "$FIX/fixture-abort.yaml" --json -q --db "$V1" --run-id again-abort >"$T/abort.jsonl" || fail "fjm-sim abort run"
close_jsonl "$FIX/fixture-abort.jsonl" "$T/abort.jsonl"
"$SIM" "$FIX/fixture-abort.yaml" --json -q --db "$F3" --run-id again-abort | cmp - "$T/abort.jsonl" || fail "aborted run: fresh file's JSON"
[ "$(sums "$V1" again-abort)" = "$(sums "$F3" again-abort)" ] || fail "aborted run: checksums != a fresh file's"
cmp <("$HIST" --db "$V1" export fixture-abort -k 1 --what trace | cut -d, -f1-2) <("$HIST" --db "$V1" export again-abort -k 1 --what trace | cut -d, -f1-2) \
  || fail "aborted run: trace ticks != the distributed run's"
"$SIM" "$FIX/fixture-abort.yaml" -q --db "$V1" --run-id abort7 --iterations 1 --trace-every 7 \
  --trace "$T/abort7.csv" >/dev/null || fail "fjm-sim --trace-every 7"
[ "$(rsql "$V1" "SELECT trace_rows || ' ' || abort_tick FROM iterations WHERE run_id = 'abort7'")" = "4 20" ] \
  || fail "abort7: trace_rows/abort_tick $(rsql "$V1" "SELECT trace_rows || ' ' || abort_tick FROM iterations WHERE run_id = 'abort7'")"
[ "$(rsql "$V1" "SELECT group_concat(tick) FROM (SELECT tick FROM traces WHERE run_id = 'abort7' ORDER BY tick)")" = "0,7,14,20" ] \
  || fail "abort7: stored ticks"
[ "$(cut -d, -f2 "$T/abort7.csv" | tail -n +2 | paste -sd,)" = "0,7,14,20" ] || fail "abort7: --trace ticks"
[ "$(tail -1 "$T/abort7.csv" | cut -d, -f12,13)" = "nan,nan" ] || fail "abort7: u, u_sat at the abort tick are not nan"
[ "$(rsql "$V1" "SELECT count(*) FROM iterations WHERE trace_rows IS NULL")" = 0 ] || fail "trace_rows not filled"
[ "$(rsql "$V1" "SELECT count(*) FROM runs WHERE created_by IS NULL")" = 3 ] || fail "created_by of the v1 runs"
"$SIM" "$FIX/fixture.yaml" -q --db "$V1" --run-id again 2>"$T/again2.err" >/dev/null || fail "second open"
! grep -q upgraded "$T/again2.err" || fail "second open upgraded again"
note "ok: v1 read as it is (bytes unchanged), upgraded by fjm-sim --db: results == the distributed run's (1e-9), bits == a fresh file's"

# --- errors: one line on stderr, nothing on stdout, the table's exit code ----------------------------
expect 6 "$T/none.db: no such file" "$HIST" --db "$T/none.db" runs
sqlite3 "$T/other.db" "CREATE TABLE t(x);"
expect 7 "not an fjm-ailc database" "$HIST" --db "$T/other.db" runs
echo "text" >"$T/text.db"
expect 7 "not an SQLite database" "$HIST" --db "$T/text.db" runs
cp "$DB" "$T/newer.db"
sqlite3 "$T/newer.db" "UPDATE meta SET value='99' WHERE key='schema_version'"
expect 8 "schema version 99 is newer than this fjm-ailc (3)" "$HIST" --db "$T/newer.db" runs
expect 8 "schema version 99 is newer than this fjm-ailc (3)" "$SIM" "$SHORT" -q --db "$T/newer.db"
expect 9 "no run 'nope' in $DB; runs: $RUN" "$HIST" --db "$DB" iterations nope
expect 10 "run '$RUN' has iterations 0..2, not 9" "$HIST" --db "$DB" export "$RUN" -k 9
expect 2 "--what" "$HIST" --db "$DB" export "$RUN" -k 0 --what neither
expect 1 "is the database itself" "$HIST" --db "$DB" export "$RUN" -k 0 --csv "$DB"
echo "plant: {M: 2.0" >"$T/bad.yaml"
expect 2 "fjm-sim: error: " "$SIM" "$T/bad.yaml"
expect 2 "--trace-every" "$SIM" "$SHORT" --trace-every 0
"$HIST" --help | grep -q "11  gnuplot missing or failed" || fail "--help has no exit-code table"
[ "$(sha256sum "$DB" | cut -d' ' -f1)" = "$SHA" ] || fail "$DB changed"
note "ok: error exit codes 1, 2, 6, 7, 8, 9, 10, 11 with one-line messages"
