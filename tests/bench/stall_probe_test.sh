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
python3 - "${TMPDIR:-/tmp}/stall_probe.$$" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
cpu_rows = [r for r in rows if r["cpu"] != "any"]
assert cpu_rows, rows
for r in rows:
    assert r["period_us"] == 100 and 2900 <= r["periods"] <= 3002, r
    th = r["thresholds"]
    assert [t["gap_us"] for t in th] == [1, 5, 20, 100], th
    for a, b in zip(th, th[1:]):
        assert a["periods_percent"] >= b["periods_percent"], th
        if r["cpu"] != "any":
            assert a["gaps"] >= b["gaps"] and a["lost_ms"] >= b["lost_ms"], th
    for t in th:
        assert 0 <= t["periods_percent"] <= 100, t
        if r["cpu"] != "any":
            # a gap > X us loses more than X us; a gap touches at most its length / period + 2 periods
            assert t["lost_ms"] * 1000 * (1 + 1e-3) >= t["gaps"] * t["gap_us"], t  # %.4g rounding
            assert t["periods_percent"] / 100 * r["periods"] <= (t["lost_ms"] * 10 + 2 * t["gaps"]) * (1 + 1e-3) + 1e-9, (r, t)
    if r["cpu"] != "any":
        assert r["max_gap_us"] * 1000 >= th[0]["gap_us"] * 1000 or th[0]["gaps"] == 0, r
any_rows = [r for r in rows if r["cpu"] == "any"]
assert len(any_rows) == (1 if len(cpu_rows) > 1 else 0), rows
for a in any_rows:
    for k, t in enumerate(a["thresholds"]):
        each = [c["thresholds"][k]["periods_percent"] for c in cpu_rows]
        assert max(each) * (1 - 1e-3) <= t["periods_percent"] <= sum(each) * (1 + 1e-3), (t, each)  # %.4g
print(f"stall probe: {len(cpu_rows)} CPU(s) consistent; gaps > 1 us on CPU {cpu_rows[0]['cpu']}: {cpu_rows[0]['thresholds'][0]['gaps']}")
PY
# --pause-ms: the periods inside the pauses are not counted (1.2 s with a 500 ms pause after
# 500 ms: about 0.7 s observed)
"$probe" --seconds 1.2 --cpu "${cpus%%,*}" --period-us 100 --pause-ms 500 --json >"${TMPDIR:-/tmp}/stall_probe.$$"
python3 - "${TMPDIR:-/tmp}/stall_probe.$$" <<'PY'
import json, sys
r = json.loads(open(sys.argv[1]).readline())
assert r["pause_ms"] == 500 and 5000 <= r["periods"] <= 7100, r
print(f"stall probe: {r['periods']} of 12000 periods observed with a 500 ms pause")
PY
for bad in "--cpu x" "--thresholds-us 50 20" "--seconds 0" "--period-us 0" "--pause-ms 901"; do
  rc=0; "$probe" $bad >/dev/null 2>&1 || rc=$?
  [ "$rc" = 2 ] || { echo "fjm-stall-probe $bad: exit $rc, expected 2"; exit 1; }
done
echo "stall probe: usage errors exit 2"
