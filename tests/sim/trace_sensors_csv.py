# Part of tests/sim/trace_sensors.sh: the measured x1 of the trace is quantised and within half a step of x1_true.
import csv, math, sys
R = 2 * math.pi / 2**20
rows = list(csv.DictReader(open(sys.argv[1])))
assert list(rows[0].keys())[-1] == "x1_true", list(rows[0].keys())
assert len(rows) == 2 * (5000 // 7 + 1 + 1), len(rows)  # ticks 0, 7, ... and the last (5000)
differ = 0
for r in rows:
    x1, xt = float(r["x1"]), float(r["x1_true"])
    assert abs(x1 / R - round(x1 / R)) < 1e-6, r          # a multiple of the resolution
    assert abs(x1 - xt) <= R / 2 * (1 + 1e-9), r           # within half a step of the truth
    assert float(r["e1"]) == x1 - float(r["y_d"]), r       # the controller's e1 is the measured one
    differ += x1 != xt
assert differ > len(rows) * 0.9, differ
