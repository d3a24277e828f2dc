# Part of tests/arm/arm_sim.sh: the JSON lines of fjm-sim on the two-link arm (no abort, per-joint
# figures, joint 2 learns).
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
for k, r in enumerate(rows):
    assert r["iteration"] == k and not r["violated"] and "abort_tick" not in r, r
    assert len(r["joints"]) == 2 and all(j["saturated_ticks"] == 0 for j in r["joints"]), r
    assert all(0 < j["J"] < 0.07 and len(j["theta_T"]) == 11 for j in r["joints"]), r
assert rows[1]["joints"][1]["J"] < rows[0]["joints"][1]["J"], "joint 2 did not learn"
