# Part of tests/history/history_db.sh: the last learning row equals the reported delta_T and theta_T.
import json, sys
last = open(sys.argv[1]).read().strip().split("\n")[-1].split(",")
rep = json.loads(open(sys.argv[2]).read().strip().split("\n")[-1])
assert int(last[0]) == 5000, last[0]
assert float(last[2]) == rep["delta_T"], (last[2], rep["delta_T"])
assert [float(x) for x in last[3:]] == rep["theta_T"]
