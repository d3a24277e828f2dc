#!/usr/bin/env bash
# fjm-controller --handshake-stall (deploy/docs/security.md section 8): a peer of the controller's identity CA
# (by the CA subject it announces) whose handshake never completes, while the memory is not
# found, makes the controller start again with a new DDS participant, each time waiting twice as
# long; a peer of another CA does not. The stranger here is a plant of a second PKI whose CA has
# the same subject (FJM_PKI_CA_OU) but another key: it never authenticates. With the memory and
# the plant there, the stranger changes nothing: the secured run prints fjm-sim's JSON lines.
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
FJM_PKI_CA_OU=twin make_pki "$T/pki"
FJM_PKI_CA_OU=twin make_pki "$T/twin"
make_pki "$T/other"
ca_subject() { openssl x509 -in "$1/ca/identity_ca.cert.pem" -noout -subject; }
[ "$(ca_subject "$T/pki")" = "$(ca_subject "$T/twin")" ] || fail "FJM_PKI_CA_OU did not give the same CA subject"
[ "$(ca_subject "$T/pki")" != "$(ca_subject "$T/other")" ] || fail "two PKIs' identity CAs have the same subject"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"

# 1. the stranger announces this CA's subject, no memory: a new participant after 1 s, 2 s, ...
FJM_SECURITY=$T/twin start twin "$PLANT" --scenario "$SHORT" --run-id st
rc=0
FJM_SECURITY=$T/pki bounded 60 "$CONTROLLER" --scenario "$SHORT" --run-id st --memory-timeout 4000 \
  --handshake-stall 1000 >/dev/null 2>"$T/renew.log" || rc=$?
[ $rc = 4 ] || { cat "$T/renew.log"; fail "controller exit $rc, expected 4 (no learning memory)"; }
n=$(grep -c "starting this controller's DDS participant again" "$T/renew.log" || true)
[ "$n" -ge 2 ] || { cat "$T/renew.log"; fail "$n new participants, expected at least 2"; }
grep -q "pending for 1.0 s while waiting for the learning memory" "$T/renew.log" &&
  grep -q "pending for 2.0 s while waiting for the learning memory" "$T/renew.log" ||
  { cat "$T/renew.log"; fail "the waits before a new participant are not 1 s, then 2 s"; }
note "a stranger of this CA's subject, no memory: $n new participants, then exit 4"
kill -TERM "$PID_twin"; wait "$PID_twin" 2>/dev/null || true

# 2. a stranger of another CA: never waited for (exit 4 at the memory timeout, no new participant)
FJM_SECURITY=$T/other start other "$PLANT" --scenario "$SHORT" --run-id st
rc=0
FJM_SECURITY=$T/pki bounded 60 "$CONTROLLER" --scenario "$SHORT" --run-id st --memory-timeout 3000 \
  --handshake-stall 1000 >/dev/null 2>"$T/other.log" || rc=$?
[ $rc = 4 ] || { cat "$T/other.log"; fail "controller exit $rc, expected 4"; }
! grep -q "DDS participant again" "$T/other.log" || { cat "$T/other.log"; fail "a new participant for a peer of another CA"; }
note "a stranger of another CA: no new participant"

# 3. the stranger of this CA's subject beside a whole secured cell: the run is fjm-sim's
FJM_SECURITY=$T/twin start twin2 "$PLANT" --scenario "$SHORT" --run-id st
export FJM_SECURITY=$T/pki
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id st
bounded 120 "$CONTROLLER" --scenario "$SHORT" --run-id st --json --handshake-stall 1000 \
  >"$T/ctl.jsonl" 2>"$T/controller.log" || fail "secured controller exit $?"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || fail "secured JSON lines differ from fjm-sim"
n=$(grep -c "DDS participant again" "$T/controller.log" || true)
note "beside the stranger: JSON lines == fjm-sim ($n new participants)"
echo "ok: handshake stall"
