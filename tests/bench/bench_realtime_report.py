# The results of tests/bench/bench_realtime.sh: from the trials' plant logs and latency
# histograms in T, one JSON line per case (stdout), OUT/realtime_latency.md (the table) and
# OUT/realtime_latency.dat (us, then the count of each case; its "# meta" line holds what
# bench_realtime_plot.py needs to draw the figure again from this file alone).
#   python3 bench_realtime_report.py T OUT TRIALS "CASES" PRIORITY DT
import json, re, sys
T, out, trials, cases, prio, dt = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4].split(), sys.argv[5], float(sys.argv[6])
def quantile(h, n, q):
    want = max(1, int(q * n + 0.999999)); seen = 0
    for us in sorted(h):
        seen += h[us]
        if seen >= want: return us + 1 if us < 4999 else ">= 5000"
    return None
rows, hists = [], {}
for c in cases:
    late, ticks, h, mx, per, aborted = 0, 0, {}, 0.0, [], 0
    for i in range(1, trials + 1):
        log = open(f"{T}/plant-{c}-{i}.log").read()
        # every attempt of the trial (the controller restarts an aborted one)
        ms = re.findall(r"iteration 0 realtime: (\d+) periods, (\d+) late commands \(([0-9.]+)%\).*?max (\d+) us", log)
        if not ms:
            per.append(None); continue
        done = "iteration 0 done" in log
        aborted += not done
        p, l = sum(int(m[0]) for m in ms), sum(int(m[1]) for m in ms)
        late += l; ticks += p
        per.append(f"{100.0 * l / max(p, 1):.2f} %" + ("" if done and len(ms) == 1 else f" ({len(ms)} attempts{'' if done else ', none complete'})"))
        mx = max(mx, max(float(m[3]) for m in ms))
        for line in open(f"{T}/h-{c}-{i}.txt"):
            us, n = map(int, line.split()); h[us] = h.get(us, 0) + n
    n = sum(h.values()); hists[c] = h
    r = {"bench": "realtime", "case": c, "trials": trials, "aborted_trials": aborted, "ticks": ticks, "late": late,
         "late_percent": round(100.0 * late / ticks, 4) if ticks else None, "late_percent_per_trial": per,
         "latency_us": {"p50": quantile(h, n, .5), "p99": quantile(h, n, .99),
                        "p99.9": quantile(h, n, .999), "max": mx}}
    rows.append(r); print(json.dumps(r))
with open(f"{out}/realtime_latency.md", "w") as f:
    f.write("| case | late commands (periods run) | late per trial | latency p50 | p99 | p99.9 | max |\n")
    f.write("|---|---|---|---|---|---|---|\n")
    for r in rows:
        l = r["latency_us"]
        f.write(f"| {r['case']} | {r['late']} of {r['ticks']} ({r['late_percent']} %) | {', '.join(str(p) for p in r['late_percent_per_trial'])} "
                f"| {l['p50']} us | {l['p99']} us | {l['p99.9']} us | {l['max']:.0f} us |\n")
print(open(f"{out}/realtime_latency.md").read())
top = max([max(h) for h in hists.values() if h] + [250])
with open(f"{out}/realtime_latency.dat", "w") as f:
    f.write("# us " + " ".join(cases) + "\n")
    f.write("# meta " + json.dumps({"dt": dt, "trials": trials, "priority": prio, "top_us": top}) + "\n")
    for us in range(0, min(top, 4999) + 1):
        f.write(f"{us} " + " ".join(str(hists[c].get(us, 0)) for c in cases) + "\n")
