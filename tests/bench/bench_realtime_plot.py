# The figure of tests/bench/bench_realtime.sh (gnuplot, pngcairo): the command-latency
# histogram of every case, from a realtime_latency.dat that bench_realtime_report.py wrote.
#   python3 bench_realtime_plot.py DAT PNG
# A .dat without its "# meta" line (written before that line existed) is drawn as a 5 kHz run of
# 3 trials per case at priority 50, its last row the largest latency.
import json, os, subprocess, sys, tempfile
dat, png = sys.argv[1], sys.argv[2]
with open(dat) as f:
    head = f.readline().split()
    second = f.readline()
    last = None
    for line in f:
        if line.strip() and not line.startswith("#"):
            last = line
cases = head[2:]
if second.startswith("# meta "):
    meta = json.loads(second[len("# meta "):])
else:
    meta = {"dt": 0.0002, "trials": 3, "priority": "50", "top_us": int(last.split()[0])}
dt, trials, prio, top = float(meta["dt"]), meta["trials"], meta["priority"], meta["top_us"]
rate, budget = f"{1 / dt / 1000:g} kHz", round(dt * 1e6)
labels = {"quiet-normal": "no hog, normal scheduling", "quiet-rt": f"no hog, --rt-priority {prio}",
          "hog-normal": "CPU hog on CPU 1, normal scheduling", "hog-rt": f"CPU hog on CPU 1, --rt-priority {prio}"}
plots = ", ".join(f"'{dat}' using 1:($${k + 2}>0?$${k + 2}:NaN) with steps lw 2 title '{labels.get(c, c)}'"
                  .replace("$$", "$") for k, c in enumerate(cases))
script = f"""set terminal pngcairo size 1000,560 font ',11'
set output '{png}'
set title 'fjm-plant --realtime at {rate}: command latency, {trials} x 6 s per case (paper M1)'
set xlabel 'command latency: period start (state i written) to command i received [us], 1 us bins'
set ylabel 'periods'
set logscale y
set logscale x
set xrange [10:{max(top + 50, 1.5 * budget)}]
set grid
set arrow from {budget}, graph 0 to {budget}, graph 1 nohead dt 2 lc rgb 'red'
set label 'deadline (next period, {budget} us)' at {budget * 1.03}, graph 0.95 tc rgb 'red'
plot {plots}
"""
with tempfile.NamedTemporaryFile("w", suffix=".gp", delete=False) as f:
    f.write(script)
try:
    subprocess.run(["gnuplot", f.name], check=True)
finally:
    os.unlink(f.name)
