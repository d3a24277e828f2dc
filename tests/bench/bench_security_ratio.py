# The summary line of tests/bench/bench_security.sh: each configuration's median over plain's.
import json, statistics, sys
rows = [r for r in map(json.loads, open(sys.argv[1])) if "us_per_tick" in r]
def med(config, key):
    v = [r[key] for r in rows if r["config"] == config]
    return statistics.median(v) if v else None
base, cbase = med("plain", "us_per_tick"), med("plain", "cpu_us_per_tick")
out = {"bench": "security_ratio", "rounds": max(r["round"] for r in rows),
       "plain_us_per_tick": round(base, 1), "plain_cpu_us_per_tick": round(cbase, 1)}
for name in dict.fromkeys(r["config"] for r in rows):
    if name != "plain":
        out[name + "_over_plain"] = round(med(name, "us_per_tick") / base, 2)
        out[name + "_cpu_over_plain"] = round(med(name, "cpu_us_per_tick") / cbase, 2)
out["json_identical"] = sys.argv[2] == "true"
print(json.dumps(out))
