#!/usr/bin/env bash
# Every start-up error of --security: exit code 12 and one line that names the file and says
# what is wrong (fjm_security's checks run before Fast DDS sees the files). Also: FJM_SECURITY
# is read; without security a participant whose transport leaves the host warns once, a
# loopback-only one does not.
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
make_pki "$T/pki"
make_pki "$T/other"

# expect_error NAME PATTERN [fjm-plant args...]: exit 12, exactly one error line, matching
# (PROG=fjm-controller or fjm-memory: that service instead)
expect_error() {
  local name=$1 pat=$2 rc=0 prog=("$PLANT" --scenario "$SHORT"); shift 2
  case "${PROG:-}" in
    fjm-controller) prog=("$CONTROLLER" --scenario "$SHORT" --memory-timeout 2000) ;;
    fjm-memory) prog=("$MEMORY" --db "$T/never.db") ;;
  esac
  timeout 20 "${prog[@]}" "$@" >"$T/$name.log" 2>&1 || rc=$?
  [ $rc -eq 12 ] || { cat "$T/$name.log"; fail "$name: exit $rc, expected 12"; }
  local lines
  lines=$(grep -c "\[error\]" "$T/$name.log" || true)
  [ "$lines" = 1 ] || { cat "$T/$name.log"; fail "$name: $lines error lines, expected 1"; }
  grep "\[error\]" "$T/$name.log" | grep -qE -- "$pat" || { cat "$T/$name.log"; fail "$name: message does not match '$pat'"; }
  note "$name: $(grep '\[error\]' "$T/$name.log" | sed 's/.*\[error\] //')"
}
# broken NAME: a fresh copy of the plant's identity directory in $T/NAME, path printed
broken() { rm -rf "$T/$1"; cp -a "$T/pki/plant" "$T/$1"; echo "$T/$1"; }

expect_error no_dir "the security directory '.*/nowhere' does not exist" --security "$T/nowhere"
FJM_SECURITY=$T/nowhere expect_error env_var "the security directory '.*/nowhere' does not exist"
d=$(broken missing); rm "$d/cert.pem"
expect_error missing_cert "the identity certificate '.*/missing/cert.pem' does not exist" --security "$d"
d=$(broken unreadable); rm "$d/key.pem"
if [ "$(id -u)" = 0 ]; then mkdir "$d/key.pem"; else cp "$T/pki/plant/key.pem" "$d/key.pem"; chmod 000 "$d/key.pem"; fi
expect_error unreadable_key "(cannot read the private key '.*/unreadable/key.pem': Permission denied|the private key '.*/unreadable/key.pem' is a directory)" --security "$d"
d=$(broken garbage); echo "not a certificate" >"$d/identity_ca.cert.pem"
expect_error not_pem "the identity CA certificate '.*/garbage/identity_ca.cert.pem' is not a PEM certificate" --security "$d"

FJM_PKI_STARTDATE=20200101000000Z FJM_PKI_ENDDATE=20210101000000Z make_pki "$T/expired"
expect_error expired "the identity certificate '.*/expired/plant/cert.pem' \(CN=fjm-plant\) expired on Jan  1 00:00:00 2021 GMT" --security "$T/expired"
FJM_PKI_STARTDATE=20350101000000Z FJM_PKI_ENDDATE=20360101000000Z make_pki "$T/future"
expect_error not_yet_valid "the identity certificate '.*/future/plant/cert.pem' \(CN=fjm-plant\) is not valid yet: valid from Jan  1 00:00:00 2035 GMT" --security "$T/future"

d=$(broken wrong_key); cp "$T/pki/memory/key.pem" "$d/key.pem"
expect_error key_mismatch "the private key '.*/wrong_key/key.pem' does not match the identity certificate '.*/wrong_key/cert.pem' \(CN=fjm-plant\)" --security "$d"
d=$(broken foreign_cert); cp "$T/other/plant/cert.pem" "$T/other/plant/key.pem" "$d/"
expect_error other_ca "the identity certificate '.*/foreign_cert/cert.pem' \(CN=fjm-plant\) is not signed by the identity CA '.*/foreign_cert/identity_ca.cert.pem' \(unable to get local issuer certificate\)" --security "$d"

d=$(broken tampered); sed -i 's|<topic>fjm/plant_state</topic>|<topic>fjm/control_command</topic>|' "$d/permissions.p7s"
grep -q "fjm/control_command" "$d/permissions.p7s" || fail "tampering did not change the permissions"
expect_error tampered_permissions "the signature of the permissions file '.*/tampered/permissions.p7s' does not verify with the permissions CA" --security "$d"
d=$(broken foreign_gov); cp "$T/other/plant/governance.p7s" "$d/governance.p7s"
expect_error other_ca_governance "the signature of the governance '.*/foreign_gov/governance.p7s' does not verify with the permissions CA" --security "$d"
d=$(broken other_subject); cp "$T/pki/memory/permissions.p7s" "$d/permissions.p7s"
expect_error other_subject "the permissions file '.*/other_subject/permissions.p7s' grants 'CN=fjm-memory', not this certificate's subject 'CN=fjm-plant'" --security "$d"

# a role mix-up: a service given another role's identity (the certificate's subject is
# CN=fjm-ROLE), or a viewer given a service's
PROG=fjm-controller expect_error role_mixup "the identity in '.*/pki/plant' is CN=fjm-plant, not fjm-controller's \(CN=fjm-controller\)" --security "$T/pki/plant"
PROG=fjm-memory expect_error role_mixup_memory "the identity in '.*/pki/controller' is CN=fjm-controller, not fjm-memory's" --security "$T/pki/controller"
expect_error role_viewer_as_plant "the identity in '.*/pki/viewer' is CN=fjm-viewer.*, not fjm-plant's" --security "$T/pki/viewer"
# fjm-probe plays the attacker with any identity: not checked; fjm-monitor (viewer) is
if [ -x "$FJM_BIN/monitor/fjm-monitor" ]; then
  rc=0; timeout 20 "$FJM_BIN/monitor/fjm-monitor" --security "$T/pki/plant" --timeout 1 >"$T/mon_mixup.log" 2>&1 || rc=$?
  [ $rc = 12 ] && grep -q "is the service identity CN=fjm-plant, not a viewer's" "$T/mon_mixup.log" ||
    { cat "$T/mon_mixup.log"; fail "fjm-monitor with the plant's identity: exit $rc"; }
fi

# the domain: secured services run on 0..230 (make-pki.sh's governance; Cyclone DDS 0.10 refuses
# a governance naming 231 or 232), and the governance and permissions must cover it
for dom in 231 232; do
  expect_error domain_$dom "domain $dom cannot be secured: secured services run on domain ids 0..230" --security "$T/pki" --domain $dom
done
FJM_DOMAIN=231 expect_error domain_env "domain 231 cannot be secured" --security "$T/pki"
rc=0; timeout 20 "$PLANT" --scenario "$SHORT" --domain 233 --security "$T/pki" >"$T/domain_233.log" 2>&1 || rc=$?
[ $rc = 2 ] || { cat "$T/domain_233.log"; fail "--domain 233: exit $rc, expected 2 (usage)"; }
d=$(broken narrow_gov)
sed 's|<max>230</max>|<max>10</max>|' "$d/governance.xml" >"$T/narrow.xml"
openssl smime -sign -text -in "$T/narrow.xml" -out "$d/governance.p7s" \
  -signer "$T/pki/ca/permissions_ca.cert.pem" -inkey "$T/pki/ca/permissions_ca.key.pem"
expect_error governance_domain "the governance '.*/narrow_gov/governance.p7s' has no rule for domain $FJM_DOMAIN" --security "$d"
d=$(broken narrow_perm)
sed 's|<max>230</max>|<max>10</max>|' "$d/permissions.xml" >"$T/narrow.xml"
openssl smime -sign -text -in "$T/narrow.xml" -out "$d/permissions.p7s" \
  -signer "$T/pki/ca/permissions_ca.cert.pem" -inkey "$T/pki/ca/permissions_ca.key.pem"
expect_error permissions_domain "the permissions file '.*/narrow_perm/permissions.p7s' allows nothing on domain $FJM_DOMAIN" --security "$d"

# a private key its group or others may read (or write) is refused, as ssh does, with the chmod
for mode in 0666 0644 0640 0604; do
  d=$(broken key_$mode); chmod $mode "$d/key.pem"
  expect_error key_mode_$mode "the private key '.*/key_$mode/key.pem' is accessible by group or others \(mode $mode\): only its owner may read it \(run: chmod 600 '.*/key_$mode/key.pem'\)" --security "$d"
done
d=$(broken key_0400); chmod 0400 "$d/key.pem"
run_briefly_ok() { timeout 3 "$PLANT" --scenario "$SHORT" "$@" >"$T/ok.log" 2>&1 || true; grep -q "DDS-Security on: identity CN=fjm-plant" "$T/ok.log" || { cat "$T/ok.log"; fail "plant with $* did not start"; }; }
run_briefly_ok --security "$d"

# the certificate revocation list: another CA's, or not a CRL (a CRL that revokes this
# certificate: security.revocation)
d=$(broken crl_other); cp "$T/other/plant/identity_crl.pem" "$d/identity_crl.pem"
expect_error crl_other_ca "the certificate revocation list '.*/crl_other/identity_crl.pem' is not signed by the identity CA" --security "$d"
d=$(broken crl_garbage); echo "not a CRL" >"$d/identity_crl.pem"
expect_error crl_garbage "the certificate revocation list '.*/crl_garbage/identity_crl.pem' is not a PEM CRL" --security "$d"

# the warning of an unauthenticated domain: once with a transport that leaves the host, never
# on loopback, never when secured
run_briefly() { local name=$1; shift; timeout 3 "$PLANT" --scenario "$SHORT" "$@" >"$T/$name.log" 2>&1 || true; }
run_briefly udp --udp-only
[ "$(grep -c "DDS-Security is off and this participant's transport is not loopback-only" "$T/udp.log")" = 1 ] ||
  { cat "$T/udp.log"; fail "--udp-only without security: expected one warning"; }
run_briefly loopback
grep -q "DDS-Security is off" "$T/loopback.log" && fail "loopback-only participant warned"
run_briefly udp_secured --udp-only --security "$T/pki"
grep -q "DDS-Security is off" "$T/udp_secured.log" && fail "secured participant warned"
grep -q "DDS-Security on: identity CN=fjm-plant" "$T/udp_secured.log" || { cat "$T/udp_secured.log"; fail "secured plant did not start"; }
note "warning: once with --udp-only, none on loopback, none when secured"
echo "ok: every start-up error gives exit 12 and its sentence"
