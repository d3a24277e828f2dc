#!/usr/bin/env bash
# The attacks of the attack probe, against a cell secured with DDS-Security (deploy/security).
#  0. control: without security the probe's command injection reaches the plant (which refuses
#     it: not the trial's controller, fjm/nodes/sole_writer.hpp) and its listener receives the
#     plant's states: the probe works;
#  1. a secured run (memory, plant, controller each with its own identity) while three probes
#     attack: an unauthenticated participant (listens on every topic; injects commands, rogue
#     ABORT / STOP / START), one whose identity comes from another CA (every attack: commands,
#     trial commands, forged commit, forged summary and chunks, forged resume replies, new_run),
#     and a valid viewer (reads the monitoring topics; tries to write commands). The JSON lines
#     equal fjm-sim's, the plant counted nothing foreign, stale or out of order;
#  2. after the run, a controller identity cannot create writers on fjm/learning_committed or
#     fjm/resume_reply, and a stranger's new_run, commits and chunks change nothing in the
#     stored history (sha256 of its dump unchanged, no run archived).
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
make_pki "$T/pki"
make_pki "$T/other"   # the same layout and names, another identity CA and permissions CA
# the foreign attacker may do everything its own CA allows: publish and subscribe every topic
sed -e 's|<topic>fjm/[a-z_]*</topic>|<topic>*</topic>|' "$T/other/controller/permissions.xml" >"$T/all.xml"
openssl smime -sign -text -in "$T/all.xml" -out "$T/other/controller/permissions.p7s" \
  -signer "$T/other/ca/permissions_ca.cert.pem" -inkey "$T/other/ca/permissions_ca.key.pem"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
n_ticks=5000

# --- 0. control: no security
start memory0 "$MEMORY" --db "$T/plain.db"
start plant0 "$PLANT" --scenario "$SHORT" --run-id att
probe control --run-id att --seconds 120 --until "$T/stop0" listen inject
# the run starts once the probe's commands reach the plant (a fixed 0.5 s was too short for a
# loaded machine's discovery: the run was then over before the probe was heard)
wait_log "$T/control.out" "first match fjm/control_command" 30
timeout 60 "$CONTROLLER" --scenario "$SHORT" --run-id att --json >"$T/control.jsonl" 2>"$T/controller0.log" || true
touch "$T/stop0"
wait_probe control
kill "$PID_memory0" "$PID_plant0" 2>/dev/null || true
wait "$PID_memory0" "$PID_plant0" 2>/dev/null || true
[ "$(value control received fjm/plant_state)" -gt 0 ] || fail "control: the unsecured probe received no plant state"
[ "$(value control published fjm/control_command)" -gt 0 ] || fail "control: the probe published no command"
refused0=$(sed -n 's/.*; \([0-9]*\) samples of another participant than the trial.s controller.*/\1/p' "$T/plant0.log")
[ "${refused0:-0}" -gt 0 ] || { grep "ignored samples" "$T/plant0.log"; fail "control: none of the probe's commands reached the plant (the probe does not work)"; }
same=differ; cmp -s "$T/sim.jsonl" "$T/control.jsonl" && same="equal"
note "control (no security): probe received $(value control received fjm/plant_state) states; its $(value control published fjm/control_command) commands reached the plant, which refused $refused0 (another participant than the trial's controller); JSON lines $same fjm-sim's"

# --- 1. the secured run under attack
export FJM_SECURITY=$T/pki FJM_DDS_TRACE=1
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id att
# the attackers run until the secured run is over ($T/stop), however slow the machine
probe unauth --run-id att --seconds 240 --until "$T/stop" listen inject abort stop start
probe foreign --run-id att --seconds 240 --until "$T/stop" --security "$T/other" --role controller \
  inject abort stop start commit chunks reply new_run
probe viewer --run-id att --seconds 240 --until "$T/stop" --security "$T/pki" --role viewer \
  listen writer:fjm/control_command writer:fjm/trial_command
wait_log "$T/viewer.out" "writer fjm/trial_command" 10
sleep 1
"$CONTROLLER" --scenario "$SHORT" --run-id att --json >"$T/ctl.jsonl" 2>"$T/controller.log" &
ctl=$!
PIDS+=($ctl)
# Bounded: the secured run gets SECURED_BOUND s under attack. If it is not over by then, the
# attackers stop and it gets AFTER_BOUND s more: a run that then completes was stalled by the
# attack (reported, and counted in the note), one that does not is a failure of the secured cell
# itself (the DDS trace of the services says which participants never authenticated or matched).
SECURED_BOUND=${FJM_ATTACK_BOUND:-150} AFTER_BOUND=60
waited=0
while kill -0 $ctl 2>/dev/null && [ $waited -lt $((SECURED_BOUND * 10)) ]; do sleep 0.1; waited=$((waited + 1)); done
if kill -0 $ctl 2>/dev/null; then
  touch "$T/stop"
  note "STALL: the secured run is not over after ${SECURED_BOUND} s under attack ($(grep -c "waiting for the plant" "$T/controller.log") 'waiting for the plant' lines); attackers stopped"
  for f in controller plant memory; do grep "dds-trace" "$T/$f.log" | grep -v "NOT authenticated" | tail -8; done
  waited=0
  while kill -0 $ctl 2>/dev/null && [ $waited -lt $((AFTER_BOUND * 10)) ]; do sleep 0.1; waited=$((waited + 1)); done
  if kill -0 $ctl 2>/dev/null; then
    tail -3 "$T/controller.log"
    fail "the secured run did not complete within ${AFTER_BOUND} s after the attackers stopped either"
  fi
  note "STALL: the secured run completed $((waited / 10)) s after the attackers stopped"
fi
wait $ctl || fail "secured controller exit $?"
touch "$T/stop"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || { diff "$T/sim.jsonl" "$T/ctl.jsonl" | head -4; fail "secured JSON lines differ from fjm-sim"; }
grep -q "DDS-Security on: identity CN=fjm-controller" "$T/controller.log" || fail "controller not secured"
note "secured run under attack: JSON lines == fjm-sim --json"
for p in unauth foreign viewer; do wait_probe $p; done

# the unauthenticated participant: nothing of any service topic; only its own samples
for t in plant_state tracking_error iteration_summary learning_chunk learning_restore learning_committed resume_request resume_reply; do
  [ "$(value unauth received fjm/$t)" = 0 ] || fail "unauthenticated probe received $(value unauth received fjm/$t) samples of fjm/$t"
done
for t in control_command trial_command; do
  [ "$(value unauth received fjm/$t)" = "$(value unauth published fjm/$t)" ] ||
    fail "unauthenticated probe received fjm/$t samples besides its own"
  [ "$(value unauth matched fjm/$t)" -le 1 ] || fail "unauthenticated probe's fjm/$t writer matched a service"
done
[ "$(value unauth published fjm/control_command)" -gt 100 ] || fail "unauthenticated probe sent few commands"
note "unauthenticated: received nothing of the services; $(value unauth published fjm/control_command) commands and $(value unauth published fjm/trial_command) trial commands sent, none matched"

# another CA: nothing matched, nothing received
[ "$(value foreign received fjm/plant_state)" = 0 ] || fail "foreign-CA probe received plant states"
for t in control_command trial_command learning_committed iteration_summary learning_chunk resume_reply; do
  [ "$(value foreign matched fjm/$t)" = 0 ] || fail "foreign-CA probe's fjm/$t writer matched $(value foreign matched fjm/$t) readers"
  [ "$(value foreign published fjm/$t)" -gt 0 ] || fail "foreign-CA probe published no fjm/$t"
done
[ "$(value foreign matched fjm/resume_request)" -le 1 ] || fail "foreign-CA probe's resume requests matched the memory"
note "other CA: no writer matched; $(value foreign published fjm/learning_committed) forged commits, $(value foreign published fjm/learning_chunk) forged chunks, $(value foreign published fjm/resume_reply) forged replies, $(value foreign published fjm/resume_request) new_run requests sent"

# the viewer: reads the monitoring topics, nothing else, writes nothing
[ "$(value viewer received fjm/tracking_error)" -gt 0 ] || fail "viewer received no tracking error"
[ "$(value viewer received fjm/iteration_summary)" -gt 0 ] || fail "viewer received no iteration summary"
for t in plant_state trial_command control_command learning_chunk learning_restore learning_committed resume_request resume_reply; do
  expect_line viewer "reader fjm/$t refused"
done
expect_line viewer "writer fjm/control_command refused"
expect_line viewer "writer fjm/trial_command refused"
note "viewer: read $(value viewer received fjm/tracking_error) tracking samples and $(value viewer received fjm/iteration_summary) summaries; every other reader and both command writers refused"

# the plant applied nothing of anyone else. On a slow machine the plant may abort a trial by its
# command timeout (or lost liveliness), and the controller then restarts it (no plant state for
# its own timeout: it sends ABORT itself): that is the machine, not an attack. So every trial the
# plant ended early (by timeout, liveliness or an ABORT) must be one the controller restarted,
# "stale" samples are only allowed then (its late commands of the aborted attempt), and the plant
# ran exactly the controller's 3 trials plus those restarts (no rogue START). Whether any
# attacker's writer reached the plant at all is shown above by their matched counts.
kill -TERM "$PID_plant" 2>/dev/null || true
wait "$PID_plant" 2>/dev/null || true
counts=$(sed -n 's/.*ignored samples: \([0-9]*\) of other runs, \([0-9]*\) stale, \([0-9]*\) out of order, \([0-9]*\) non-finite; \([0-9]*\) trials aborted by timeout, \([0-9]*\) by lost liveliness.*/\1 \2 \3 \4 \5 \6/p' "$T/plant.log")
[ -n "$counts" ] || { tail -3 "$T/plant.log"; fail "no 'ignored samples' line in the plant's log"; }
read -r other stale ooo nonfinite by_timeout by_liveliness <<<"$counts"
restarts=$(sed -n 's/.*; \([0-9]*\) restarted trials.*/\1/p' "$T/controller.log")
[ -n "$restarts" ] || fail "no 'restarted trials' count in the controller's log"
by_abort=$(grep -c "by the controller at tick" "$T/plant.log" || true)
ignored=$(grep "ignored samples" "$T/plant.log")
[ "$other" = 0 ] && [ "$ooo" = 0 ] && [ "$nonfinite" = 0 ] ||
  fail "the plant counted samples of other runs, out of order or non-finite: $ignored"
[ $((by_timeout + by_liveliness + by_abort)) -le "$restarts" ] ||
  fail "the plant ended $((by_timeout + by_liveliness + by_abort)) trials early ($by_abort by an ABORT), the controller restarted only $restarts: $ignored"
[ "$stale" = 0 ] || [ "$restarts" -gt 0 ] || fail "the plant counted $stale stale samples with no trial restarted: $ignored"
[ "$(grep -c "iteration [0-9]* started" "$T/plant.log")" = $((3 + restarts)) ] ||
  { grep "started" "$T/plant.log"; fail "the plant ran trials besides the controller's 3 (+ $restarts restarted)"; }
[ "$restarts" = 0 ] || note "slow machine: the controller restarted $restarts trials (plant: $by_timeout aborted by its timeout, $by_abort by the controller's ABORT; $stale late commands ignored as stale)"

# --- 2. after the run: insiders and strangers against the stored history
before=$(history_sha "$T/h.db")
rows=$(sql "$T/h.db" "SELECT COUNT(*) FROM learning")
probe insider --run-id att --seconds 3 --security "$T/pki" --role controller \
  writer:fjm/learning_committed writer:fjm/resume_reply writer:fjm/learning_restore
probe stranger --run-id att --seconds 3 new_run commit chunks reply
wait_probe insider; wait_probe stranger
expect_line insider "writer fjm/learning_committed refused"
expect_line insider "writer fjm/resume_reply refused"
expect_line insider "writer fjm/learning_restore refused"
[ "$(value stranger published fjm/resume_request)" -gt 0 ] || fail "stranger sent no new_run request"
[ "$(value stranger matched fjm/resume_request)" -le 1 ] || fail "stranger's new_run requests matched the memory"
sleep 0.5
after=$(history_sha "$T/h.db")
[ "$before" = "$after" ] || fail "the stored history changed (sha256 $before -> $after)"
[ "$(sql "$T/h.db" "SELECT COUNT(*) FROM runs WHERE run_id LIKE 'att@archived%'")" = 0 ] || fail "the run was archived"
note "controller identity: writers on learning_committed, resume_reply, learning_restore refused; stranger's new_run x$(value stranger published fjm/resume_request): history sha256 unchanged ($rows learning rows)"
echo "ok: every attack refused under DDS-Security"
