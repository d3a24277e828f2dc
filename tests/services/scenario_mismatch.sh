#!/usr/bin/env bash
# Restarting with a different scenario under the same run id is refused with a clear message;
# --new-run starts afresh and keeps the old history (archived).
source "$(dirname "$0")/lib.sh"
sed 's/kc: 0.07/kc: 0.08/' "$SHORT" >"$T/other.yaml"
grep -q "kc: 0.08" "$T/other.yaml" || fail "could not derive the second scenario"
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id same
"$CONTROLLER" --scenario "$SHORT" --run-id same --iterations 1 >/dev/null 2>"$T/first.log" || fail "first run"
rc=0
"$CONTROLLER" --scenario "$T/other.yaml" --run-id same --iterations 1 >/dev/null 2>"$T/second.log" || rc=$?
[ $rc -eq 3 ] || fail "expected exit 3 for a refused run, got $rc"
grep -q "refused run 'same'" "$T/second.log" || fail "no clear refusal message"
grep -q -- "--new-run" "$T/second.log" || fail "the message does not say how to proceed"
grep "refused" "$T/second.log"
[ "$(sql "$T/h.db" "SELECT COUNT(*) FROM iterations WHERE run_id = 'same'")" = 1 ] || fail "stored run changed"
echo "ok: a different scenario under the same run id is refused (exit 3)"
