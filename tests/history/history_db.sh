#!/usr/bin/env bash
# fjm-history against a database made by a real distributed run (fjm-memory, fjm-plant,
# fjm-controller over DDS on the short M1 scenario, T = 1 s, 3 iterations):
#   - `iterations --json` equals the controller's JSON lines byte for byte (also while the
#     memory still has the file open);
#   - `export` writes n + 1 = 5001 learning rows and the stored trace rows; every value is a
#     number or nan;
#   - `plot` writes non-empty SVG and PNG files of the requested size;
#   - missing file (6), non-fjm SQLite file (7), newer schema (8), unknown run (9), unknown
#     iteration (10), missing gnuplot (11): one line on stderr and the exit code of the one table
#     (fjm/cli/exit_codes.hpp);
#   - fjm-sim --db of the same scenario stores the same learning checksums (and trace rows);
#   - the database file's sha256 is unchanged by every subcommand.
source "$(dirname "$0")/../services/lib.sh"
HIST=${FJM_HISTORY:-$FJM_BIN/history/fjm-history}
[ -x "$HIST" ] || fail "no fjm-history at $HIST"
command -v python3 >/dev/null || fail "python3 is needed"
DB=$T/h.db
RUN=hist
source "$(dirname "$0")/lib_history.sh"  # rsql, h, ok, expect

# stop NAME...: SIGTERM (the services shut down cleanly: the memory closes the file, Fast DDS
# removes its shared-memory segments), then wait up to 10 s.
stop() {
  local name pid i
  for name in "$@"; do
    pid=$(eval echo "\$PID_$name")
    kill -TERM "$pid" 2>/dev/null || true
  done
  for name in "$@"; do
    pid=$(eval echo "\$PID_$name")
    for i in $(seq 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
    kill -0 "$pid" 2>/dev/null && note "$name did not stop within 10 s" || wait "$pid" 2>/dev/null || true
  done
}

note "distributed run '$RUN' (domain $FJM_DOMAIN)"
start memory "$MEMORY" --db "$DB"
start plant "$PLANT" --scenario "$SHORT" --run-id "$RUN"
"$CONTROLLER" --scenario "$SHORT" --run-id "$RUN" --json >"$T/ctl.jsonl" 2>"$T/controller.log" \
  || fail "controller exit $?"
[ "$(wc -l <"$T/ctl.jsonl")" -eq 3 ] || fail "expected 3 JSON lines from the controller"

# While the memory still has the file open (WAL mode, live writer).
"$HIST" --db "$DB" iterations "$RUN" --json >"$T/live.jsonl" 2>"$T/live.err" \
  || fail "iterations --json with the memory running: exit $? ($(cat "$T/live.err"))"
cmp "$T/ctl.jsonl" "$T/live.jsonl" || fail "iterations --json (memory running) != controller JSON"
stop plant memory

SHA=$(sha256sum "$DB" | cut -d' ' -f1)

# --- the same run in process: fjm-sim --db stores the same learning (and the same trace) ----------
"$SIM" "$SHORT" --json -q --db "$T/sim.db" --run-id "$RUN" >"$T/sim.jsonl" || fail "fjm-sim --db: exit $?"
cmp "$T/ctl.jsonl" "$T/sim.jsonl" || fail "fjm-sim --json != controller JSON"
sums() { rsql "$1" "SELECT iteration || ' ' || checksum || ' ' || samples FROM iterations WHERE run_id = '$RUN' ORDER BY iteration"; }
[ "$(sums "$DB")" = "$(sums "$T/sim.db")" ] || fail "learning checksums: distributed $(sums "$DB") != fjm-sim --db $(sums "$T/sim.db")"
for k in 0 1 2; do
  "$HIST" --db "$DB" export "$RUN" -k $k --what trace >"$T/dist_tr.csv"
  "$HIST" --db "$T/sim.db" export "$RUN" -k $k --what trace >"$T/sim_tr.csv"
  cmp "$T/dist_tr.csv" "$T/sim_tr.csv" || fail "iteration $k: the distributed trace differs from fjm-sim --db's"
done
note "ok: fjm-sim --db holds the same learning checksums and trace rows as the distributed run"

# --- runs, iterations --------------------------------------------------------------------
ok runs
grep -Eq "^$RUN +M1 +short-m1-T1 +3/3 " "$T/out" || { cat "$T/out"; fail "runs: no line for $RUN"; }
ok runs --json
python3 "$(dirname "$0")/history_db_runs.py" "$T/out" || fail "runs --json"
ok iterations "$RUN" --json
cmp "$T/ctl.jsonl" "$T/out" || { diff "$T/ctl.jsonl" "$T/out" | head; fail "iterations --json != controller JSON lines"; }
ok iterations "$RUN"
[ "$(wc -l <"$T/out")" -eq 4 ] || fail "iterations table: expected header + 3 rows"
note "ok: iterations --json == controller --json (3 lines), runs, table"

# --- export ------------------------------------------------------------------------------
check_csv() {  # FILE HEADER ROWS
  python3 "$(dirname "$0")/check_csv.py" "$@" || fail "CSV check of $1"
}
LHEAD="tick,t,delta_hat,theta_1,theta_2,theta_3,theta_4,theta_5,theta_6,theta_7,theta_8,theta_9,theta_10,theta_11"
THEAD="iteration,tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat"
for k in 0 1 2; do
  ok export "$RUN" --iteration $k --what learning
  check_csv "$T/out" "$LHEAD" 5001
  ntr=$(rsql "$DB" "SELECT COUNT(*) FROM traces WHERE run_id = '$RUN' AND iteration = $k")
  [ "$ntr" -gt 0 ] || fail "no trace rows stored for iteration $k"
  ok export "$RUN" --iteration $k --what trace
  check_csv "$T/out" "$THEAD" "$ntr"
done
ok export "$RUN" --iteration last --what learning --csv "$T/last.csv"
[ ! -s "$T/out" ] || fail "export --csv FILE also wrote to stdout"
"$HIST" --db "$DB" export "$RUN" -k 2 >"$T/k2.csv"
cmp "$T/last.csv" "$T/k2.csv" || fail "--csv FILE differs from stdout / 'last' is not iteration 2"
# The last learning sample is what the iteration reported as delta_T (same digits as %.17g).
python3 "$(dirname "$0")/history_db_learning.py" "$T/k2.csv" "$T/ctl.jsonl" || fail "learning CSV vs delta_T"
note "ok: export learning 3 x 5001 rows, trace rows as stored, numbers only"

# --- plot --------------------------------------------------------------------------------
if command -v gnuplot >/dev/null; then
  ok plot "$RUN" --out "$T/fig" --width 800 --height 500
  for f in ${RUN}_tracking ${RUN}_control ${RUN}_error J_comparison; do
    for ext in svg png; do
      [ -s "$T/fig/$f.$ext" ] || fail "plot: $f.$ext missing or empty"
      grep -qxF "$T/fig/$f.$ext" "$T/out" || fail "plot did not list $f.$ext"
    done
    dims=$(od -An -tu1 -j16 -N8 "$T/fig/$f.png" |
           awk '{print $1*16777216 + $2*65536 + $3*256 + $4 "x" $5*16777216 + $6*65536 + $7*256 + $8}')
    [ "$dims" = 800x500 ] || fail "$f.png is $dims, not 800x500"
    [ "$(head -c 8 "$T/fig/$f.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$f.png: no PNG signature"
    grep -q '<svg' "$T/fig/$f.svg" && grep -q 'width="800" height="500"' "$T/fig/$f.svg" \
      || fail "$f.svg: not an 800x500 SVG"
    [ -s "$T/fig/$f.gp" ] || fail "plot: no script $f.gp"
  done
  for f in ${RUN}_iterations.csv ${RUN}_trace_k0.csv ${RUN}_trace_k2.csv; do
    [ -s "$T/fig/$f" ] || fail "plot: data file $f missing"
  done
  check_csv "$T/fig/${RUN}_trace_k0.csv" "$THEAD" "$(rsql "$DB" "SELECT COUNT(*) FROM traces WHERE run_id = '$RUN' AND iteration = 0")"
  note "ok: plot wrote 4 figures x (svg, png) at 800x500, with their CSV data and scripts"
else
  note "SKIP plot figures: gnuplot is not installed (apt-get install gnuplot-nox)"
fi
FJM_GNUPLOT=$T/no-gnuplot h plot "$RUN" --out "$T/fig2"
[ $RC -eq 11 ] || fail "plot without gnuplot: exit $RC, expected 11"
grep -q "gnuplot not found: apt-get install gnuplot-nox" "$T/err" || fail "plot without gnuplot: $(cat "$T/err")"

# --- errors: one line on stderr, nothing on stdout, the documented exit code ------------------
expect 6 "$T/none.db: no such file" "$HIST" --db "$T/none.db" runs
sqlite3 "$T/other.db" "CREATE TABLE t(x); INSERT INTO t VALUES(1);"
OSHA=$(sha256sum "$T/other.db")
expect 7 "$T/other.db: not an fjm-ailc database" "$HIST" --db "$T/other.db" runs
expect 7 "$T/other.db: not an fjm-ailc database" "$HIST" --db "$T/other.db" iterations "$RUN"
[ "$(sha256sum "$T/other.db")" = "$OSHA" ] || fail "the non-fjm database was modified"
echo "just text, not a database at all" >"$T/text.db"
expect 7 "$T/text.db: not an SQLite database" "$HIST" --db "$T/text.db" runs
cp "$DB" "$T/newer.db"
sqlite3 "$T/newer.db" "UPDATE meta SET value='99' WHERE key='schema_version'"
NSHA=$(sha256sum "$T/newer.db")
expect 8 "$T/newer.db: schema version 99 is newer than this fjm-ailc (3)" "$HIST" --db "$T/newer.db" runs
expect 8 "schema version 99 is newer" "$HIST" --db "$T/newer.db" export "$RUN" -k 0
[ "$(sha256sum "$T/newer.db")" = "$NSHA" ] || fail "the newer-schema database was modified"
expect 9 "no run 'nope' in $DB; runs: $RUN" "$HIST" --db "$DB" iterations nope
expect 9 "no run 'nope' in $DB; runs: $RUN" "$HIST" --db "$DB" export nope -k 0
expect 9 "no run 'nope' in $DB; runs: $RUN" "$HIST" --db "$DB" plot "$RUN" nope --out "$T/fig3"
[ ! -e "$T/fig3" ] || fail "plot with an unknown run wrote $T/fig3"
expect 10 "run '$RUN' has iterations 0..2, not 9" "$HIST" --db "$DB" export "$RUN" --iteration 9
expect 10 "run '$RUN' has iterations 0..2, not 9" "$HIST" --db "$DB" export "$RUN" --iteration 9 --what trace
expect 2 "" "$HIST" --db "$DB" export "$RUN" --iteration 0 --what neither
expect 2 "" "$HIST" --db "$DB"
expect 1 "is the database itself" "$HIST" --db "$DB" export "$RUN" -k 0 --csv "$DB"

# --- a read-only directory (as user nobody; only when run as root) --------------------------
# A WAL-mode reader needs FILE-shm; without write access to the directory and no pending WAL
# the file is read as immutable; with a pending WAL the tool says why it cannot read it.
if [ "$(id -u)" -eq 0 ] && command -v setpriv >/dev/null &&
   setpriv --reuid=65534 --regid=65534 --clear-groups test -x "$HIST"; then
  mkdir "$T/ro"
  cp "$DB" "$T/ro/h.db"
  chmod 755 "$T" "$T/ro"
  chmod 644 "$T/ro/h.db"
  as_nobody() { setpriv --reuid=65534 --regid=65534 --clear-groups "$HIST" "$@"; }
  as_nobody --db "$T/ro/h.db" iterations "$RUN" --json >"$T/ro.jsonl" 2>"$T/ro.err" \
    || fail "read-only directory: exit $? ($(cat "$T/ro.err"))"
  cmp "$T/ctl.jsonl" "$T/ro.jsonl" || fail "read-only directory: iterations --json differs"
  [ "$(ls "$T/ro")" = h.db ] || fail "read-only directory: files appeared: $(ls "$T/ro")"
  head -c 4096 /dev/urandom >"$T/ro/h.db-wal"
  rc=0
  as_nobody --db "$T/ro/h.db" runs >/dev/null 2>"$T/ro.err" || rc=$?
  [ $rc -eq 7 ] && grep -q "is pending" "$T/ro.err" \
    || fail "read-only directory, pending WAL: exit $rc: $(cat "$T/ro.err")"
  chmod 700 "$T"
  note "ok: read-only directory (as nobody): read as immutable; a pending WAL is refused"
else
  note "SKIP read-only directory case (needs root, setpriv and a binary user nobody can run)"
fi

[ "$(sha256sum "$DB" | cut -d' ' -f1)" = "$SHA" ] || fail "$DB changed"
[ "$(rsql "$DB" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check"
note "ok: missing/non-fjm/text/newer-schema files, unknown run/iteration, bad arguments; $DB unchanged (sha256 $SHA)"
