# Part of tests/bench/stall_probe_test.sh: the periods inside --pause-ms are not counted.
import json, sys
r = json.loads(open(sys.argv[1]).readline())
assert r["pause_ms"] == 500 and 5000 <= r["periods"] <= 7100, r
print(f"stall probe: {r['periods']} of 12000 periods observed with a 500 ms pause")
