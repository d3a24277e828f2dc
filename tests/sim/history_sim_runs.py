# Part of tests/sim/history_sim_db.sh: fjm-history runs --json of the fjm-sim --db run.
import json, sys
r = [json.loads(l) for l in open(sys.argv[1])]
assert [x["run_id"] for x in r] == ["simrun"], r
assert r[0]["created_by"].startswith("fjm-ailc ") and r[0]["created_by"].endswith(" (fjm-sim)"), r
assert r[0]["iterations"] == 3 and r[0]["n_ticks"] == 5000, r
