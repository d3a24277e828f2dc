# Part of tests/history/history_db.sh: fjm-history runs --json of the distributed run.
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
assert [r["run_id"] for r in runs] == ["hist"], runs
r = runs[0]
assert r["method"] == "M1" and r["iterations"] == 3 and r["iterations_planned"] == 3, r
assert r["created_by"].startswith("fjm-ailc ") and "fjm-sim" not in r["created_by"], r
assert r["n_ticks"] == 5000 and isinstance(r["last_J"], float), r
