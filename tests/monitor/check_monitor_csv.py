#!/usr/bin/env python3
"""Checks fjm-monitor --csv output against the controller's --json lines and the memory's SQLite.

usage: check_monitor_csv.py MONITOR_CSV CONTROLLER_JSONL MEMORY_DB RUN_ID EVERY N_TICKS ITERATIONS

Every comparison of numbers is exact: the monitor prints %.17g, the controller prints the
shortest round-trip form, SQLite stores the double; all parse to the same binary64 value.
"""
import json
import math
import sqlite3
import sys

TRACK_HEADER = "tracking,run_id,iteration,tick,t,y_d,x1,e1,e_r,eps1,s,lower,upper,u,u_sat"
SUMMARY_HEADER = ("summary,run_id,iteration,J,max_abs_e1_after_Ts,violated,abort_tick,delta_T,"
                  "wall_time_s,ticks")
TRACK_VALUES = TRACK_HEADER.split(",")[4:]


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def same(a, b):
    """Exact equality; NaN (monitor 'nan', SQLite NULL) equals NaN."""
    if a is None or b is None or math.isnan(a) or math.isnan(b):
        return (a is None or math.isnan(a)) and (b is None or math.isnan(b))
    return a == b


def main():
    csv_path, jsonl_path, db_path, run_id = sys.argv[1:5]
    every, n_ticks, iterations = (int(x) for x in sys.argv[5:8])

    lines = open(csv_path).read().splitlines()
    if lines[:2] != [TRACK_HEADER, SUMMARY_HEADER]:
        fail("CSV headers: %r" % lines[:2])
    tracking, summaries = {}, {}
    for line in lines[2:]:
        f = line.split(",")
        if f[0] == "tracking" and len(f) == 15:
            if f[1] != run_id:
                fail("tracking row of another run: " + line)
            key = (int(f[2]), int(f[3]))
            if key in tracking:
                fail("tracking row printed twice: " + line)
            tracking[key] = [float(v) for v in f[4:]]  # float('nan') parses 'nan'
        elif f[0] == "summary" and len(f) == 10:
            if f[1] != run_id:
                fail("summary of another run: " + line)
            summaries.setdefault(int(f[2]), f)
        else:
            fail("unexpected CSV line: " + line)

    # Summaries == the controller's JSON lines.
    ctl = [json.loads(l) for l in open(jsonl_path) if l.strip()]
    if len(ctl) != iterations or sorted(summaries) != list(range(iterations)):
        fail("summaries of iterations %s, controller printed %d lines" % (sorted(summaries), len(ctl)))
    for j in ctl:
        s = summaries[j["iteration"]]
        checks = [("J", float(s[3]), float(j["J"])),
                  ("max_abs_e1_after_Ts", float(s[4]), float(j["max_abs_e1_after_Ts"])),
                  ("delta_T", float(s[7]), float(j["delta_T"])),
                  ("violated", int(s[5]), int(j["violated"])),
                  ("abort_tick", int(s[6]), int(j.get("abort_tick", -1)))]
        for name, got, want in checks:
            if not same(got, want):
                fail("iteration %d: %s monitor %r, controller %r" % (j["iteration"], name, got, want))

    # Tracking rows: exactly the ticks with tick % every == 0 of every iteration.
    want_ticks = set(range(0, n_ticks + 1, every))
    for k in range(iterations):
        got = {t for (i, t) in tracking if i == k}
        if got != want_ticks:
            fail("iteration %d: %d tracking rows, missing ticks %s, unexpected %s" % (
                k, len(got), sorted(want_ticks - got)[:10], sorted(got - want_ticks)[:10]))

    # Tracking values == what the memory stored (the memory reads the same topic with Fast DDS).
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    q = "SELECT %s FROM traces WHERE run_id=? AND iteration=? AND tick=?" % ", ".join(TRACK_VALUES)
    for (k, tick), values in sorted(tracking.items()):
        row = db.execute(q, (run_id, k, tick)).fetchone()
        if row is None:
            fail("memory has no trace row for iteration %d tick %d" % (k, tick))
        for name, got, want in zip(TRACK_VALUES, values, row):
            if not same(got, want):
                fail("iteration %d tick %d: %s monitor %r, memory %r" % (k, tick, name, got, want))
    stored = db.execute("SELECT COUNT(*) FROM traces WHERE run_id=?", (run_id,)).fetchone()[0]
    print("ok: %d summaries equal the controller's JSON; %d tracking rows equal the memory's "
          "traces (%d rows stored)" % (len(summaries), len(tracking), stored))
    print("stored=%d" % stored)


if __name__ == "__main__":
    main()
