#!/usr/bin/env bash
# fjm-monitor (Cyclone DDS 0.10 with its DDS-Security plugins) reads a secured run (Fast DDS 2.9)
# with the viewer identity of make-pki.sh: every tracking sample the memory stored and the 3
# summaries arrive. A monitor without --security on the same domain gets nothing (exit 1 after
# its --timeout).
here=$(cd "$(dirname "$0")" && pwd)
export FJM_QOS_PROFILE=$FJM_SRC/tests/monitor/fastdds_loopback.xml
source "$FJM_SRC/tests/services/lib.sh"
source "$FJM_SRC/tests/security/lib.sh"
export CYCLONEDDS_URI=file://$FJM_SRC/deploy/cyclonedds_loopback.xml
MONITOR=$FJM_BIN/monitor/fjm-monitor
make_pki "$T/pki"
viewer_cn=$(openssl x509 -in "$T/pki/viewer/cert.pem" -noout -subject -nameopt RFC2253)
"$MONITOR" --security "$T/pki" --csv --every 50 --iterations 3 --timeout 60 >"$T/mon.csv" 2>"$T/monitor.log" &
PIDS+=($!); PID_monitor=$!
"$MONITOR" --timeout 8 >"$T/plain.csv" 2>"$T/plain.log" &
PIDS+=($!); PID_plain=$!
wait_log "$T/monitor.log" "waiting for the controller" 10
export FJM_SECURITY=$T/pki
"$CONTROLLER" --scenario "$SHORT" --run-id mon --json --memory-timeout 60000 \
  >"$T/ctl.jsonl" 2>"$T/controller.log" &
PIDS+=($!); PID_controller=$!
# Once (on a machine loaded by parallel builds) the Cyclone viewer and the Fast DDS controller
# never authenticated, with no message on either side; a second monitor then matched. Retry once
# and say so (an open interop issue, deploy/docs/security.md section 6).
matched() { grep -q "fjm/tracking_error: 1 writer(s) matched" "$T/monitor.log" &&
            grep -q "fjm/iteration_summary: 1 writer(s) matched" "$T/monitor.log"; }
for i in $(seq 300); do matched && break; sleep 0.1; done
if ! matched; then
  note "RETRY: the secured monitor did not match the controller within 30 s; starting it again"
  kill -TERM "$PID_monitor" 2>/dev/null || true; wait "$PID_monitor" 2>/dev/null || true
  "$MONITOR" --security "$T/pki" --csv --every 50 --iterations 3 --timeout 60 >"$T/mon.csv" 2>"$T/monitor.log" &
  PIDS+=($!); PID_monitor=$!
  for i in $(seq 300); do matched && break; sleep 0.1; done
  matched || fail "the secured monitor did not match the controller's writers (twice)"
fi
sleep 0.5
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SHORT" --run-id mon
wait "$PID_controller" || fail "controller exit $?"
wait "$PID_monitor" || fail "secured monitor exit $?"
rc=0; wait "$PID_plain" || rc=$?
kill -TERM "$PID_memory"; wait "$PID_memory" || true
grep -q "DDS-Security on: identity CN=fjm-viewer" "$T/monitor.log" || fail "monitor not secured"
received=$(sed -n 's/.*tracking samples received \([0-9]*\),.*/\1/p' "$T/monitor.log")
stored=$(sql "$T/h.db" "SELECT COUNT(*) FROM traces WHERE run_id = 'mon'")
[ "${received:-0}" -ge $((3 * 501)) ] || fail "secured monitor received ${received:-?} tracking samples, want >= 1503"
[ "$received" -eq "$stored" ] || fail "memory stored $stored trace rows, the monitor received $received"
grep -q "summaries received [0-9]* (3 distinct iterations)" "$T/monitor.log" || fail "secured monitor summaries"
[ "$rc" = 1 ] || fail "unauthenticated monitor exit $rc, expected 1 (nothing received)"
grep -q "tracking samples received 0, printed 0; summaries received 0" "$T/plain.log" || fail "unauthenticated monitor received samples"
grep -q "handshake.*failed" "$T/monitor.log" && fail "handshake failures in the monitor's log"
note "Cyclone viewer ($viewer_cn) read $received tracking samples (= stored) and 3 summaries; the unauthenticated monitor none"
echo "ok: fjm-monitor (Cyclone) reads the secured run as a viewer"
