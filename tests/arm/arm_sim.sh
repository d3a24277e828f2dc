#!/usr/bin/env bash
# fjm-sim on an arm scenario: the table, the JSON lines (two iterations, per-joint figures, no
# abort), and the options that have no arm counterpart yet refused with exit 2 and one line.
set -euo pipefail
sim=${FJM_SIM:?} src=${FJM_SRC:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
arm2=$src/deploy/scenarios/arm2_m1.yaml
"$sim" "$arm2" --iterations 2 --json -q > "$tmp/out.jsonl"
[ "$(wc -l < "$tmp/out.jsonl")" -eq 2 ] || { echo "expected 2 JSON lines"; cat "$tmp/out.jsonl"; exit 1; }
python3 "$src/tests/arm/arm_sim_check.py" "$tmp/out.jsonl"
"$sim" "$arm2" --iterations 1 -q | head -1 | grep -q "J_2" || { echo "table header without J_2"; exit 1; }
set +e
"$sim" "$arm2" --db "$tmp/h.db" -q 2> "$tmp/err"; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q -- "--db: not available for arm scenarios yet" "$tmp/err" ||
  { echo "--db: rc $rc"; cat "$tmp/err"; exit 1; }
sed 's/kc: \[0.07, 0.07\]/kc: [0.07]/' "$arm2" > "$tmp/bad.yaml"
set +e
"$sim" "$tmp/bad.yaml" -q 2> "$tmp/err"; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "controller.kc: expected a sequence of 2 numbers" "$tmp/err" ||
  { echo "bad kc: rc $rc"; cat "$tmp/err"; exit 1; }
echo "arm_sim: ok"
