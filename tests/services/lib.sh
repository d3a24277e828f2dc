# Shell library of the service tests (sourced). Each test gets its own DDS domain (FJM_TEST_DOMAIN,
# set per test by CMake) and its own temporary directory; every process it starts is killed on
# exit, also when the test fails.
set -euo pipefail
: "${FJM_BIN:?FJM_BIN (the services directory of the build) must be set}"
: "${FJM_SRC:?FJM_SRC (the source tree) must be set}"
export FJM_DOMAIN=${FJM_TEST_DOMAIN:-$((100 + $$ % 100))}
# Fast DDS over loopback and shared memory only (no multicast to other interfaces).
export FJM_QOS_PROFILE=${FJM_QOS_PROFILE:-$FJM_SRC/deploy/qos/fjm_fastdds_profiles.xml}
T=$(mktemp -d "${TMPDIR:-/tmp}/fjm-test.XXXXXX")
PIDS=()
SIM=$FJM_BIN/sim/fjm-sim
MEMORY=$FJM_BIN/memory/fjm-memory
PLANT=$FJM_BIN/plant/fjm-plant
CONTROLLER=$FJM_BIN/controller/fjm-controller
# FJM_TEST_SCENARIO: the same test on another short scenario (CMake runs lockstep_identity and
# resume_after_kill again with plant.measurement on, and with the lasting-learning options on).
SHORT=${FJM_TEST_SCENARIO:-$FJM_SRC/deploy/scenarios/short_m1_T1.yaml}

cleanup() {
  local rc=$?
  # SIGTERM first (the services then close their DDS entities and files), SIGKILL after 2 s.
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  local i=0
  for p in "${PIDS[@]}"; do
    while kill -0 "$p" 2>/dev/null && [ $i -lt 40 ]; do sleep 0.05; i=$((i + 1)); done
    kill -9 "$p" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  if [ $rc -ne 0 ]; then
    echo "--- test failed (exit $rc); logs in $T:"
    for f in "$T"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -20 "$f"; }; done
  else
    rm -rf "$T"
  fi
  exit $rc
}
trap cleanup EXIT

source "$(dirname "${BASH_SOURCE[0]}")/../common/shell.sh"

# start NAME CMD... : runs CMD in the background with its stderr+stdout in $T/NAME.log;
# the pid is in PID_<NAME>. The log is emptied here, before CMD starts: the redirection of a
# background command happens in the child, later, and a wait_log right after a restart under the
# same NAME could otherwise read the previous run's log (services.dds_flag once did, in CI).
start() {
  local name=$1; shift
  : >"$T/$name.log"
  "$@" >>"$T/$name.log" 2>&1 &
  PIDS+=($!)
  printf -v "PID_$name" '%s' $!
}
