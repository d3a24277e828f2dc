# Part of tests/bench/stall_probe_test.sh: the report of fjm-stall-probe --json is consistent.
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
