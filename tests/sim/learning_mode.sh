#!/usr/bin/env bash
# controller.learning_mode with fjm-sim (no DDS): --learning-mode overrides the key and the
# outputs say which mode ran (only then); learn_until with fjm-sim --db stopped and resumed
# (before and after it froze) gives the JSON lines of one uninterrupted run: the resume replays
# the stored iterations into the learning schedule.
FJM_BIN=${FJM_BIN:-.} FJM_SRC=${FJM_SRC:?}
source "$FJM_SRC/tests/services/lib.sh"
SIM=${FJM_SIM:-$FJM_BIN/sim/fjm-sim}
# The short paper task (T = 1 s) on a fixed reference, 8 iterations.
sed -e 's/^  iterations: .*/  iterations: 8/' -e '/_per_iteration:/d' \
  "$FJM_SRC/deploy/scenarios/short_m1_T1.yaml" >"$T/plain.yaml"
cp "$T/plain.yaml" "$T/until.yaml"
printf '  learning_mode: learn_until\n  learn_until_improvement: 50.0\n  learn_until_iterations: 2\n' >>"$T/until.yaml"
"$SIM" "$T/plain.yaml" --json -q >"$T/plain.jsonl" || fail "plain: exit $?"
grep -q learning "$T/plain.jsonl" && fail "a scenario without the key printed the learning field"
"$SIM" "$T/plain.yaml" --json -q --learning-mode learn | cmp - "$T/plain.jsonl" \
  || fail "--learning-mode learn (the contract) changed the output"
"$SIM" "$T/plain.yaml" -q --learning-mode freeze --iterations 2 >"$T/frozen.txt" || fail "freeze: exit $?"
grep -q '  learning$' "$T/frozen.txt" || fail "the table has no learning column with --learning-mode freeze"
"$SIM" "$T/until.yaml" --json -q >"$T/full.jsonl" || fail "until: exit $?"
grep -q '"learning": "freeze"' "$T/full.jsonl" || fail "learn_until never froze: $(cat "$T/full.jsonl")"
[[ $(head -n 1 "$T/full.jsonl") == *'"learning": "learn"'* ]] || fail "iteration 0 did not learn"
# The override with the file's learn_until keys gives the run of the key.
sed -e 's/^  learning_mode: .*/  learning_mode: freeze/' "$T/until.yaml" >"$T/frozen.yaml"
"$SIM" "$T/frozen.yaml" --json -q --learning-mode learn_until | cmp - "$T/full.jsonl"   || fail "--learning-mode learn_until differs from the key"
first=$(grep -n '"learning": "freeze"' "$T/full.jsonl" | head -n 1 | cut -d: -f1)
for stop in $((first - 1)) $((first + 1)); do
  rm -f "$T/r.db"
  "$SIM" "$T/until.yaml" --db "$T/r.db" --run-id r --iterations "$stop" --json -q >"$T/a.jsonl" \
    || fail "stop $stop: first part exit $?"
  "$SIM" "$T/until.yaml" --db "$T/r.db" --run-id r --json -q >"$T/b.jsonl" || fail "stop $stop: resume exit $?"
  cat "$T/a.jsonl" "$T/b.jsonl" | cmp - "$T/full.jsonl" \
    || fail "stop after $stop iterations: the resumed learn_until run differs from the uninterrupted one"
done
echo "ok: --learning-mode, the learning field only with the key, learn_until resumed from --db"
