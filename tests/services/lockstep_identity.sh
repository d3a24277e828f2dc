#!/usr/bin/env bash
# Three processes on the short paper M1 scenario (T = 1 s, 3 iterations): the controller's JSON
# lines are byte-identical to fjm-sim --json, and the memory holds every sample. The same with
# controller.model_adaptation on (issue 9, $ADAPT): the learned model state is stored too.
source "$(dirname "$0")/lib.sh"
start memory "$MEMORY" --db "$T/h.db"
for c in ident:"$SHORT" ident-adapt:"$ADAPT"; do
  id=${c%%:*}; scen=${c#*:}; v=${id//-/_}  # v: the id as a shell name
  "$SIM" "$scen" --json -q >"$T/sim-$id.jsonl"
  start "plant_$v" "$PLANT" --scenario "$scen" --run-id "$id"
  "$CONTROLLER" --scenario "$scen" --run-id "$id" --json >"$T/ctl-$id.jsonl" 2>"$T/controller-$id.log" \
    || fail "controller ($id) exit $?"
  cmp "$T/sim-$id.jsonl" "$T/ctl-$id.jsonl" || { diff "$T/sim-$id.jsonl" "$T/ctl-$id.jsonl" | head; fail "JSON lines differ ($id)"; }
  [ "$(wc -l <"$T/ctl-$id.jsonl")" -eq 3 ] || fail "expected 3 iterations ($id)"
  n=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning WHERE run_id = '$id'")
  [ "$n" -eq $((3 * 5001)) ] || fail "learning rows ($id): $n"
  m=$(sql "$T/h.db" "SELECT COUNT(*) FROM model_state WHERE run_id = '$id'")
  want=0; [ "$id" = ident-adapt ] && want=15
  [ "$m" -eq "$want" ] || fail "model_state rows ($id): $m, expected $want"
  echo "ok ($id): distributed JSON lines == fjm-sim --json ($(wc -l <"$T/ctl-$id.jsonl") iterations), $n learning rows, $m model_state rows"
done
[ "$(sql "$T/h.db" 'PRAGMA integrity_check')" = ok ] || fail "integrity_check"
