# Part of tests/sim/trace_sensors.sh: the stored x1 is the trace's measured one.
import csv, sqlite3, sys
db = dict(sqlite3.connect(sys.argv[1]).execute("SELECT tick, x1 FROM traces WHERE run_id = 's'"))
rows = list(csv.DictReader(open(sys.argv[2])))
assert all(db[int(r["tick"])] == float(r["x1"]) for r in rows), "x1 of the db != trace"
assert any(float(r["x1"]) != float(r["x1_true"]) for r in rows)
