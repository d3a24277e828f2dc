# Shell functions shared by the process-level tests (sourced by tests/services/lib.sh,
# tests/netns/run_netns_test.sh and tests/sweep/sweep_cli.sh). Defines functions only; no traps,
# no environment.

fail() { echo "FAIL: $*" >&2; exit 1; }
note() { echo "[$(date +%T.%N | cut -c1-12)] $*"; }

# wait_log FILE PATTERN [SECONDS]: waits until the file contains the pattern (polls every 10 ms).
wait_log() {
  local f=$1 pat=$2 secs=${3:-30} i=0
  while ! grep -q -- "$pat" "$f" 2>/dev/null; do
    i=$((i + 1))
    [ $i -le $((secs * 100)) ] || fail "'$pat' did not appear in $(basename "$f") within ${secs}s"
    sleep 0.01
  done
}

# bounded SECONDS CMD...: runs CMD in the foreground; a CMD still running after SECONDS gets
# SIGTERM (SIGKILL 5 s later) and the step fails with exit 124 and a line that says so, instead
# of the whole test hanging until CTest's timeout kills it without logs.
bounded() {
  local secs=$1 rc=0; shift
  timeout -k 5 "$secs" "$@" || rc=$?
  [ $rc -ne 124 ] || echo "TIMEOUT: $(basename "$1") still running after ${secs}s" >&2
  return $rc
}

sql() { sqlite3 -batch -noheader "$1" "$2"; }
