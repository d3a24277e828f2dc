# Part of tests/sim/history_sim_db.sh: the learning CSV's header, length and last row.
import json, sys
lines = open(sys.argv[1]).read().strip().split("\n")
assert lines[0] == "tick,t,delta_hat," + ",".join("theta_%d" % j for j in range(1, 12)), lines[0]
assert len(lines) == 5002, len(lines)
last = lines[-1].split(",")
rep = json.loads(open(sys.argv[2]).read().strip().split("\n")[-1])
assert int(last[0]) == 5000 and float(last[2]) == rep["delta_T"], (last[:3], rep["delta_T"])
assert [float(x) for x in last[3:]] == rep["theta_T"]
