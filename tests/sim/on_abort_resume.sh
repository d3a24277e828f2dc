#!/usr/bin/env bash
# controller.on_abort: last_completed with fjm-sim --db (no DDS): a run stopped after aborted
# iterations and resumed from the file learns from the last completed iteration (or from zero
# when none completed), so its JSON lines equal one uninterrupted fjm-sim run's; the contract's
# hold gives another history on the same plant (the option changes something).
FJM_BIN=${FJM_BIN:-.} FJM_SRC=${FJM_SRC:?}
source "$FJM_SRC/tests/services/lib.sh"
SIM=${FJM_SIM:-$FJM_BIN/sim/fjm-sim}
OPT=$FJM_SRC/tests/services/short_m1_options.yaml
# seed 2: iteration 0 aborts (resume from zero); seed 6, 4 iterations: 0 completes, 1 and 2 abort.
cp "$OPT" "$T/s2.yaml"
sed -e 's/seed: 2}/seed: 6}/' -e 's/iterations: 3}/iterations: 4}/' "$OPT" >"$T/s6.yaml"
for c in "s2 1" "s6 3"; do
  set -- $c
  "$SIM" "$T/$1.yaml" --json -q >"$T/$1.full.jsonl" || fail "$1: fjm-sim exit $?"
  "$SIM" "$T/$1.yaml" --db "$T/$1.db" --run-id r --iterations "$2" --json -q >"$T/$1.a.jsonl" \
    || fail "$1: first part exit $?"
  grep -q abort_tick "$(tail -n 1 "$T/$1.a.jsonl" >"$T/$1.lastline"; echo "$T/$1.lastline")" \
    || fail "$1: iteration $(( $2 - 1 )) was expected to abort"
  "$SIM" "$T/$1.yaml" --db "$T/$1.db" --run-id r --json -q >"$T/$1.b.jsonl" || fail "$1: resume exit $?"
  cat "$T/$1.a.jsonl" "$T/$1.b.jsonl" | cmp - "$T/$1.full.jsonl" \
    || fail "$1: the resumed run differs from the uninterrupted one"
  sed -e '/on_abort/d' "$T/$1.yaml" >"$T/$1.hold.yaml"
  "$SIM" "$T/$1.hold.yaml" --json -q | cmp -s - "$T/$1.full.jsonl" \
    && fail "$1: on_abort hold gives the same history"
done
echo "ok: fjm-sim --db resumed after aborted iterations equals the uninterrupted run (on_abort: last_completed)"
