# Part of tests/sweep/sweep_cli.sh: the per-iteration figures of plant.measurement are CSV columns equal to fjm-sim's.
import csv, json, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["case"] == "1"]
sim = [json.loads(l) for l in open(sys.argv[2])]
assert "J_true" in rows[0], list(rows[0])
extra = [k for k in sim[0] if k not in ("iteration", "J", "violated", "delta_T", "theta_T", "abort_tick")]
for r, j in zip(rows, sim):
    for k in extra:
        assert r[k] == repr(j[k]), (k, r[k], j[k])
    assert r["J"] == repr(j["J"])
print("ok: the per-iteration figures of plant.measurement (%s) are CSV columns equal to fjm-sim's" % ", ".join(extra))
