#!/usr/bin/env bash
# Revocation (make-pki.sh --revoke NAME, --rotate): identities that were valid, copied away before
# they were revoked, against a live secured cell.
#  0. control: the same cell with the CRL removed from the services' directories (as before
#     there was one): the old viewer reads the tracking samples and the old controller's command
#     writer matches the plant: the probes work;
#  1. the services refuse to start with a revoked certificate of their own (exit 12, one
#     sentence), fjm-monitor too;
#  2. the cell of the rotated PKI (each service loads identity_crl.pem): the revoked viewer reads
#     nothing, the rotated-out controller's commands and ABORTs match nothing, a current viewer
#     reads the run, and the JSON lines equal fjm-sim's;
#  2b. a viewer revoked while it reads: fjm-controller loads the changed CRL into a new
#     participant and the viewer reads no more;
#  3. fjm-monitor (Cyclone DDS 0.10, org.eclipse.cyclonedds.sec.auth.crl) with the rotated PKI
#     matches no writer of the rotated-out controller (started from its old directory, whose own
#     CRL does not list it), and matches the current controller's; without the CRL it matches
#     the rotated-out one (control).
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
make_pki "$T/pki" --viewer alice
cp -a "$T/pki/alice" "$T/old_alice"
cp -a "$T/pki/controller" "$T/old_controller"
make_pki "$T/pki" --revoke alice
[ ! -e "$T/pki/alice/cert.pem" ] || fail "--revoke alice kept alice's certificate"
make_pki "$T/pki" --rotate
crl=$T/pki/ca/identity_crl.pem
for c in old_alice old_controller; do
  serial=$(openssl x509 -in "$T/$c/cert.pem" -noout -serial | cut -d= -f2)
  openssl crl -in "$crl" -noout -text | grep -q "Serial Number: $serial" || fail "the CRL does not list $c ($serial)"
done
openssl verify -crl_check -CAfile "$T/pki/ca/identity_ca.cert.pem" -CRLfile "$crl" "$T/pki/controller/cert.pem" >/dev/null ||
  fail "the rotated controller certificate does not verify with the CRL"
cmp -s "$crl" "$T/pki/plant/identity_crl.pem" || fail "the plant's directory holds another CRL"
note "CRL: $(openssl crl -in "$crl" -noout -text | grep -c 'Serial Number') revoked (alice by --revoke, 4 by --rotate)"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"

# --- 1. a revoked identity of one's own: refused at start
cp -a "$T/old_controller" "$T/revoked_controller"; cp "$crl" "$T/revoked_controller/identity_crl.pem"
rc=0; timeout 20 "$CONTROLLER" --scenario "$SHORT" --security "$T/revoked_controller" >"$T/revoked_start.log" 2>&1 || rc=$?
[ $rc = 12 ] || { cat "$T/revoked_start.log"; fail "controller with a revoked certificate: exit $rc, expected 12"; }
[ "$(grep -c '\[error\]' "$T/revoked_start.log")" = 1 ] || { cat "$T/revoked_start.log"; fail "expected one error line"; }
grep -q "security: the identity certificate '.*/revoked_controller/cert.pem' (CN=fjm-controller, serial [0-9A-F]*) was revoked on .* by '.*/identity_crl.pem'" "$T/revoked_start.log" ||
  { cat "$T/revoked_start.log"; fail "controller with a revoked certificate: not the sentence"; }
note "revoked own certificate: $(sed -n 's/.*\[error\] //p' "$T/revoked_start.log")"
if [ -x "$FJM_BIN/monitor/fjm-monitor" ]; then
  mkdir -p "$T/revoked_alice"; cp "$T/old_alice"/*.pem "$T/old_alice"/*.p7s "$T/revoked_alice/"; cp "$crl" "$T/revoked_alice/identity_crl.pem"
  rc=0; timeout 20 "$FJM_BIN/monitor/fjm-monitor" --security "$T/revoked_alice" --timeout 1 >"$T/revoked_mon.log" 2>&1 || rc=$?
  [ $rc = 12 ] && grep -q "was revoked on" "$T/revoked_mon.log" || { cat "$T/revoked_mon.log"; fail "fjm-monitor with a revoked certificate: exit $rc"; }
fi

# run_cell TAG: memory, plant and controller of the rotated PKI (FJM_SECURITY) on run TAG,
# the old viewer and old controller probing, and a current viewer; JSON lines in $T/TAG.jsonl
run_cell() {
  local tag=$1; shift
  start memory_$tag "$MEMORY" --db "$T/$tag.db"
  start plant_$tag "$PLANT" --scenario "$SHORT" --run-id $tag
  probe cur_$tag --run-id $tag --seconds 200 --until "$T/stop_$tag" --security "$T/pki" --role viewer listen
  probe alice_$tag --run-id $tag --seconds 200 --until "$T/stop_$tag" --security "$T/old_alice" --role viewer listen
  probe ctl_$tag --run-id $tag --seconds 200 --until "$T/stop_$tag" --security "$T/old_controller" --role controller "$@"
  sleep 1
  timeout 150 "$CONTROLLER" --scenario "$SHORT" --run-id $tag --json >"$T/$tag.jsonl" 2>"$T/controller_$tag.log" ||
    fail "$tag: controller exit $?"
  # the monitoring topics are reliable: give the readers a moment for the last samples
  sleep 1
  touch "$T/stop_$tag"
  for p in cur_$tag alice_$tag ctl_$tag; do wait_probe $p; done
  local m p; m=$(eval echo "\$PID_memory_$tag") p=$(eval echo "\$PID_plant_$tag")
  kill -TERM "$m" "$p" 2>/dev/null || true
  wait "$m" "$p" 2>/dev/null || true
}

export FJM_SECURITY=$T/pki
# --- 0. control: the services without the CRL (what they were before they loaded one)
mkdir -p "$T/crl_aside"
for r in plant controller memory; do mv "$T/pki/$r/identity_crl.pem" "$T/crl_aside/$r.pem"; done
run_cell ctrl writer:fjm/control_command writer:fjm/trial_command
grep -q "revoked certificate(s)" "$T/plant_ctrl.log" && fail "control: the plant loaded a CRL"
[ "$(value alice_ctrl received fjm/tracking_error)" -gt 0 ] || fail "control: the revoked viewer read nothing without a CRL (the probe does not work)"
[ "$(value ctl_ctrl matched fjm/control_command)" -ge 1 ] || fail "control: the old controller's command writer matched nothing without a CRL"
note "control (no CRL loaded): revoked viewer read $(value alice_ctrl received fjm/tracking_error) tracking samples, rotated-out controller's command writer matched $(value ctl_ctrl matched fjm/control_command) reader(s)"
for r in plant controller memory; do mv "$T/crl_aside/$r.pem" "$T/pki/$r/identity_crl.pem"; done

# --- 2. the services load the CRL
run_cell rev inject abort
for s in plant_rev memory_rev controller_rev; do
  grep -q "DDS-Security: 5 revoked certificate(s) in .*identity_crl.pem" "$T/$s.log" ||
    { head -5 "$T/$s.log"; fail "$s did not load the CRL"; }
done
cmp "$T/sim.jsonl" "$T/rev.jsonl" || { diff "$T/sim.jsonl" "$T/rev.jsonl" | head -4; fail "JSON lines differ from fjm-sim under the revoked controller's attack"; }
[ "$(value cur_rev received fjm/tracking_error)" -gt 0 ] || fail "the current viewer read nothing"
[ "$(value alice_rev received fjm/tracking_error)" = 0 ] || fail "the revoked viewer read $(value alice_rev received fjm/tracking_error) tracking samples"
[ "$(value alice_rev received fjm/iteration_summary)" = 0 ] || fail "the revoked viewer read summaries"
for t in control_command trial_command; do
  [ "$(value ctl_rev matched fjm/$t)" = 0 ] || fail "the rotated-out controller's fjm/$t writer matched $(value ctl_rev matched fjm/$t)"
  [ "$(value ctl_rev published fjm/$t)" -gt 0 ] || fail "the rotated-out controller published no fjm/$t"
done
[ "$(value ctl_rev received fjm/plant_state)" = 0 ] || fail "the rotated-out controller received plant states"
note "CRL loaded: revoked viewer read 0 (current viewer $(value cur_rev received fjm/tracking_error)); rotated-out controller: $(value ctl_rev published fjm/control_command) commands, $(value ctl_rev published fjm/trial_command) ABORTs, none matched; JSON == fjm-sim"

# a running service whose CRL file changes says once that it keeps the CRL it loaded
start plant_w "$PLANT" --scenario "$SHORT" --run-id w
wait_log "$T/plant_w.log" "plant ready" 15
make_pki "$T/pki" --revoke viewer
wait_log "$T/plant_w.log" "security: the certificate revocation list '.*/pki/plant/identity_crl.pem' changed since this participant was created: it still uses the one it loaded until it is created again" 10
kill -TERM "$PID_plant_w"; wait "$PID_plant_w" || fail "plant exit $? after its CRL changed"
[ "$(grep -c "revocation list .* changed" "$T/plant_w.log")" = 1 ] || fail "the CRL change was logged more than once"
note "CRL changed under a running plant: $(sed -n 's/.*\[warning\] //p' "$T/plant_w.log" | grep "revocation list" | head -1)"

# --- 2b. a viewer revoked while it reads a run: the controller creates its participant again
# with the changed CRL (between commits), the revoked viewer reads no more, the reissued viewer
# reads the rest, and the run ends as fjm-sim's. The run has 10 iterations (5010 tracking
# samples), so that it outlasts making the new CRL and the reload on a fast machine.
sed 's/^  iterations: 3$/  iterations: 10/' "$SHORT" > "$T/live.yaml"
grep -q "iterations: 10" "$T/live.yaml" || fail "no iterations key in $SHORT"
"$SIM" "$T/live.yaml" --json -q >"$T/sim_live.jsonl"
cp -a "$T/pki/viewer" "$T/live_viewer"
start memory_live "$MEMORY" --db "$T/live.db"
start plant_live "$PLANT" --scenario "$T/live.yaml" --run-id live
probe live --run-id live --seconds 200 --until "$T/stop_live" --security "$T/live_viewer" --role viewer listen
sleep 1
"$CONTROLLER" --scenario "$T/live.yaml" --run-id live --json >"$T/live.jsonl" 2>"$T/controller_live.log" &
ctl=$!; PIDS+=($ctl)
wait_log "$T/controller_live.log" "iteration 0 committed" 60
make_pki "$T/pki" --revoke viewer
wait_log "$T/controller_live.log" "a new participant, to load the changed certificate revocation list" 10
probe relive --run-id live --seconds 200 --until "$T/stop_live" --security "$T/pki" --role viewer listen
wait $ctl || fail "controller exit $? after loading the changed CRL"
sleep 1
touch "$T/stop_live"
wait_probe live; wait_probe relive
kill -TERM "$PID_memory_live" "$PID_plant_live" 2>/dev/null || true
wait "$PID_memory_live" "$PID_plant_live" 2>/dev/null || true
cmp "$T/sim_live.jsonl" "$T/live.jsonl" || { diff "$T/sim_live.jsonl" "$T/live.jsonl" | head -4; fail "JSON lines differ from fjm-sim after the CRL reload"; }
old_read=$(value live received fjm/tracking_error) new_read=$(value relive received fjm/tracking_error)
# the iterations committed before the controller's new participant: the revoked viewer may have
# read those and the one under way, nothing after
before=$(sed -n '1,/a new participant, to load the changed certificate revocation list/p' "$T/controller_live.log" | grep -c "committed")
[ "$old_read" -ge 501 ] || fail "the viewer read $old_read tracking samples before it was revoked, want >= 501 (iteration 0)"
[ "$before" -le 8 ] || fail "the reload came after iteration $((before - 1)) of 10: too late to tell"
[ "$old_read" -le $(( (before + 1) * 501 )) ] || fail "the revoked viewer read $old_read tracking samples: it kept reading after the CRL reload (after $before iterations)"
[ "$new_read" -gt 0 ] || fail "the reissued viewer read nothing after the CRL reload"
note "viewer revoked while reading: it read $old_read of the run's 5010 tracking samples ($before iterations committed before the controller loaded the changed CRL into a new participant); the reissued viewer read $new_read; JSON == fjm-sim"

# --- 3. the Cyclone viewer loads the CRL too
if [ -x "$FJM_BIN/monitor/fjm-monitor" ]; then
  export FJM_QOS_PROFILE=$FJM_SRC/tests/monitor/fastdds_loopback.xml
  export CYCLONEDDS_URI=file://$FJM_SRC/deploy/cyclonedds_loopback.xml
  mon_matched() { grep -q "fjm/tracking_error: 1 writer(s) matched" "$T/monitor_$1.log"; }
  # cyc_run TAG IDENTITY: a monitor, then a controller (alone: no memory answers) with IDENTITY
  cyc_run() {
    local tag=$1 id=$2 i
    "$FJM_BIN/monitor/fjm-monitor" --security "$T/pki" --run-id cyc_$tag --timeout 60 >/dev/null 2>"$T/monitor_$tag.log" &
    PIDS+=($!); eval "PID_mon_$tag=$!"
    wait_log "$T/monitor_$tag.log" "waiting for the controller" 15
    start cctl_$tag "$CONTROLLER" --scenario "$SHORT" --run-id cyc_$tag --security "$id" --memory-timeout 60000
    for i in $(seq 200); do mon_matched $tag && break; sleep 0.1; done
  }
  # control: without the CRL in the viewer's directory the monitor matches the old controller
  mv "$T/pki/viewer/identity_crl.pem" "$T/crl_aside/viewer.pem"
  cyc_run nocrl "$T/old_controller"
  mon_matched nocrl || fail "control: fjm-monitor without a CRL did not match the rotated-out controller"
  kill -TERM "$PID_cctl_nocrl" "$PID_mon_nocrl" 2>/dev/null || true; wait "$PID_cctl_nocrl" "$PID_mon_nocrl" 2>/dev/null || true
  mv "$T/crl_aside/viewer.pem" "$T/pki/viewer/identity_crl.pem"
  cyc_run old "$T/old_controller"
  mon_matched old && fail "fjm-monitor (with the CRL) matched the rotated-out controller's writer"
  grep -q "DDS-Security on: identity CN=fjm-controller" "$T/cctl_old.log" || fail "the old controller did not start"
  kill -TERM "$PID_cctl_old" "$PID_mon_old" 2>/dev/null || true; wait "$PID_cctl_old" "$PID_mon_old" 2>/dev/null || true
  cyc_run cur "$T/pki"
  mon_matched cur || fail "fjm-monitor did not match the current controller's writer either (control)"
  kill -TERM "$PID_cctl_cur" "$PID_mon_cur" 2>/dev/null || true; wait "$PID_cctl_cur" "$PID_mon_cur" 2>/dev/null || true
  note "Cyclone viewer: without a CRL it matched the rotated-out controller; with the CRL not in 20 s; the current controller matched"
fi
echo "ok: revoked and rotated-out identities are refused by a live cell"
