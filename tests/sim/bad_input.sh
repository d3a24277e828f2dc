#!/usr/bin/env bash
# Bad input is refused with one line and the table's exit code, never
# a crash, never a fake success (no DDS: fjm-memory fails before it joins a domain).
#   - 7: a scenario whose numbers overflow (q1' = 1e308, q2 = 1e308, q1 = 2e9): fjm-sim exits 1
#     with "iteration 0: non-finite numbers from tick 0 (...): the run is invalid", prints no
#     row, and with --db commits nothing of the iteration;
#   - 8: T = 4e5 s (2e9 ticks) and dt = 1e-8 (1e8 ticks) are refused at load (exit 2, at once)
#     with the memory they need and the limit;
#   - 6: a history with 8 x 64 random bytes overwritten is refused by fjm-sim --db, fjm-history
#     and fjm-memory (exit 7, "damaged"), its bytes unchanged; a valid history in a read-only
#     directory is said so by fjm-memory (exit 7, "is not writable", not "not an SQLite
#     database"), run as nobody when the test runs as root.
FJM_BIN=${FJM_BIN:-.} FJM_SRC=${FJM_SRC:?}
source "$FJM_SRC/tests/services/lib.sh"
SIM=${FJM_SIM:-$FJM_BIN/sim/fjm-sim}
HIST=${FJM_HISTORY:-$FJM_BIN/history/fjm-history}
MEM=${FJM_MEMORY:-}
[ -x "$SIM" ] || fail "no fjm-sim at $SIM"
source "$FJM_SRC/tests/history/lib_history.sh"  # rsql, expect

# --- 7: non-finite numbers ------------------------------------------------------------------
state() {  # state INDEX VALUE > FILE: the short scenario with initial_state[INDEX] = VALUE
  python3 "$FJM_SRC/tests/sim/set_initial_state.py" "$SHORT" "$1" "$2"
}
for c in "1 1e308" "2 1e308" "0 2e9"; do
  set -- $c
  state "$1" "$2" >"$T/nf.yaml"
  expect 1 "fjm-sim: error: iteration 0: non-finite numbers from tick 0 (control u NaN): the run is invalid" \
    "$SIM" "$T/nf.yaml" -q
  expect 1 "the run is invalid" "$SIM" "$T/nf.yaml" -q --json --db "$T/nf.db"
  [ "$(rsql "$T/nf.db" 'SELECT count(*) FROM iterations') $(rsql "$T/nf.db" 'SELECT count(*) FROM learning')" = "0 0" ] \
    || fail "initial_state[$1] = $2: an invalid iteration was committed"
  rm -f "$T/nf.db"
done
# Learning gains of 1.7e308 (every state plausible): the estimates overflow.
sed -e 's/^  eta: .*/  eta: 1.7e308/' -e 's/^  beta: .*/  beta: 1.7e308/' "$SHORT" >"$T/gain.yaml"
expect 1 "fjm-sim: error: iteration 0: non-finite numbers from tick 2 (theta_hat inf): the run is invalid" \
  "$SIM" "$T/gain.yaml" -q
echo "ok: non-finite runs exit 1 with one line, nothing committed"

# --- 8: what cannot be run is refused at load -------------------------------------------------
sed 's/^  T: .*/  T: 4e5/' "$SHORT" >"$T/bigT.yaml"
start_s=$(date +%s.%N)
expect 2 "fjm-sim: error: timing.T: T / dt = 2e+09 ticks per iteration needs 384 GB of learning memory; the limit is 1e+07 ticks (1.9 GB)" \
  "$SIM" "$T/bigT.yaml"
sed 's/^  dt: .*/  dt: 1e-8/' "$SHORT" >"$T/smalldt.yaml"
expect 2 "T / dt = 1e+08 ticks per iteration needs 19 GB of learning memory; the limit is 1e+07 ticks" \
  "$SIM" "$T/smalldt.yaml"
python3 -c "import sys; sys.exit(0 if float(sys.argv[2]) - float(sys.argv[1]) < 5 else 1)" \
  "$start_s" "$(date +%s.%N)" || fail "the refusals took more than 5 s"
echo "ok: 2e9 and 1e8 ticks per iteration refused at load (exit 2)"

# --- 6: a damaged history, a read-only directory ---------------------------------------------
"$SIM" "$SHORT" -q --db "$T/good.db" >/dev/null || fail "fjm-sim --db: exit $?"
cp "$T/good.db" "$T/bad.db"
python3 "$FJM_SRC/tests/sim/damage_file.py" "$T/bad.db"
SHA=$(sha256sum "$T/bad.db" | cut -d' ' -f1)
unchanged() { [ "$(sha256sum "$T/bad.db" | cut -d' ' -f1)" = "$SHA" ] || fail "$1 wrote into the damaged file"; }
expect 7 "damaged" "$SIM" "$SHORT" -q --db "$T/bad.db"; unchanged fjm-sim
if [ -x "$HIST" ]; then
  expect 7 "damaged" "$HIST" --db "$T/bad.db" runs; unchanged fjm-history
fi
if [ -n "$MEM" ]; then
  rc=0; "$MEM" --db "$T/bad.db" >"$T/mem.log" 2>&1 || rc=$?
  [ $rc -eq 7 ] || fail "fjm-memory on a damaged file: exit $rc ($(cat "$T/mem.log"))"
  grep -q "damaged" "$T/mem.log" || fail "fjm-memory does not say damaged: $(cat "$T/mem.log")"
  unchanged fjm-memory
  [ "$(grep -c . "$T/mem.log")" -eq 1 ] || fail "fjm-memory: more than one line: $(cat "$T/mem.log")"

  mkdir "$T/ro" && cp "$T/good.db" "$T/ro/m.db"
  as=()
  if [ "$(id -u)" -eq 0 ]; then
    chown -R 65534:65534 "$T/ro"; chmod 755 "$T"
    as=(setpriv --reuid=65534 --regid=65534 --clear-groups)
  fi
  chmod 555 "$T/ro"
  rc=0; "${as[@]}" "$MEM" --db "$T/ro/m.db" >"$T/mem_ro.log" 2>&1 || rc=$?
  chmod 755 "$T/ro"
  [ $rc -eq 7 ] || fail "fjm-memory in a read-only directory: exit $rc ($(cat "$T/mem_ro.log"))"
  grep -q "the directory $T/ro is not writable" "$T/mem_ro.log" || fail "not said: $(cat "$T/mem_ro.log")"
  ! grep -q "not an SQLite database" "$T/mem_ro.log" || fail "said 'not an SQLite database': $(cat "$T/mem_ro.log")"
fi
echo "ok: a damaged file refused (exit 7, not written); a read-only directory said so"
