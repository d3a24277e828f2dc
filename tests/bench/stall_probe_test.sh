#!/usr/bin/env bash
# fjm-stall-probe's report is consistent: per CPU the counts, shares and lost time do not grow with
# the threshold, the period count matches --seconds / --period-us (less the pauses of
# --pause-ms), the "any" row is at least each CPU's share and at most their sum, and bad arguments
# are usage errors (exit 2).
set -euo pipefail
probe=$1
# the first two CPUs this process may run on (a container's cpuset need not start at 0)
cpus=$(python3 -c "import os; print(','.join(str(c) for c in sorted(os.sched_getaffinity(0))[:2]))")
"$probe" --seconds 0.3 --cpu "$cpus" --period-us 100 --thresholds-us 1 5 20 100 --json >"${TMPDIR:-/tmp}/stall_probe.$$"
trap 'rm -f "${TMPDIR:-/tmp}/stall_probe.$$"' EXIT
python3 "$(dirname "$0")/stall_probe_check.py" "${TMPDIR:-/tmp}/stall_probe.$$"
# --pause-ms: the periods inside the pauses are not counted (1.2 s with a 500 ms pause after
# 500 ms: about 0.7 s observed)
"$probe" --seconds 1.2 --cpu "${cpus%%,*}" --period-us 100 --pause-ms 500 --json >"${TMPDIR:-/tmp}/stall_probe.$$"
python3 "$(dirname "$0")/stall_probe_check_pause.py" "${TMPDIR:-/tmp}/stall_probe.$$"
for bad in "--cpu x" "--thresholds-us 50 20" "--seconds 0" "--period-us 0" "--pause-ms 901"; do
  rc=0; "$probe" $bad >/dev/null 2>&1 || rc=$?
  [ "$rc" = 2 ] || { echo "fjm-stall-probe $bad: exit $rc, expected 2"; exit 1; }
done
echo "stall probe: usage errors exit 2"
