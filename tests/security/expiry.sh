#!/usr/bin/env bash
# A service whose own identity expires while it runs stops itself: one error line naming the
# file that expired, exit 12 (DDS-Security checks validity only at a handshake: without this an
# expired identity would stay connected). The plant, the memory and the controller of one run
# that lasts longer than the identities (1000 iterations of 1 s), with a PKI whose certificates
# and permissions end EXPIRE_IN s after it was made.
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
EXPIRE_IN=20
FJM_PKI_ENDDATE=$(date -u -d "+$EXPIRE_IN seconds" +%Y%m%d%H%M%SZ) make_pki "$T/pki"
end=$(date -u -d "$(openssl x509 -in "$T/pki/plant/cert.pem" -noout -enddate | cut -d= -f2)" +%s)
export FJM_SECURITY=$T/pki
sed 's/^  iterations: 3$/  iterations: 1000/' "$SHORT" > "$T/long.yaml"
grep -q "iterations: 1000" "$T/long.yaml" || fail "no iterations key in $SHORT"
start plant "$PLANT" --scenario "$T/long.yaml" --run-id exp
start memory "$MEMORY" --db "$T/h.db"
start controller "$CONTROLLER" --scenario "$T/long.yaml" --run-id exp --memory-timeout 600000
for s in plant memory controller; do wait_log "$T/$s.log" "DDS-Security on: identity CN=fjm-$s" 15; done
[ "$(date +%s)" -lt "$end" ] || fail "the certificates expired before the services started (slow machine?)"
for s in plant memory controller; do
  pid=$(eval echo "\$PID_$s") rc=0 i=0
  # at most 10 s after the end of validity
  while kill -0 "$pid" 2>/dev/null && [ "$(date +%s)" -lt $((end + 10)) ]; do sleep 0.2; done
  kill -0 "$pid" 2>/dev/null && fail "$s still running 10 s after its certificate expired"
  wait "$pid" || rc=$?
  [ $rc = 12 ] || { tail -5 "$T/$s.log"; fail "$s: exit $rc after its identity expired, expected 12"; }
  line=$(grep "\[error\]" "$T/$s.log" | head -1)
  [ "$(grep -c "\[error\]" "$T/$s.log")" = 1 ] || { cat "$T/$s.log"; fail "$s: expected one error line"; }
  grep -qE "security: the (identity certificate|permissions file) '.*/pki/$s/(cert.pem|permissions.p7s)' expired at .* UTC while running: stopping" <<<"$line" ||
    { cat "$T/$s.log"; fail "$s: not the expiry sentence"; }
  stamp=$(sed -n 's/^\[\([0-9:]*\)\..*/\1/p' <<<"$line")
  note "$s: exit 12 at $stamp (certificate end $(date -u -d @"$end" +%H:%M:%S)): ${line#*\[error\] }"
done
echo "ok: a service stops with exit 12 when its own identity expires while running"
