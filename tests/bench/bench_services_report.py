# The JSON lines of tests/bench/bench_services.sh (lockstep tick, commit, resume) for one vendor.
import json, re, sqlite3, sys, statistics
T, iters, dds, rounds = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
db = sqlite3.connect(f"{T}/b.db")
per_round, all_walls = [], []
for k in range(1, rounds + 1):
    pp = json.load(open(f"{T}/pingpong-{k}.json"))
    run = f"bench-{k}"
    rows = db.execute("SELECT iteration, wall_time_s, commit_time_s FROM iterations WHERE run_id=? ORDER BY iteration",
                      (run,)).fetchall()
    n = db.execute("SELECT n_ticks FROM runs WHERE run_id=?", (run,)).fetchone()[0] + 1
    walls = [r[1] for r in rows[:iters]]
    all_walls += walls
    tick = statistics.median(walls) / n * 1e6
    per_round.append({"pingpong_p50_us": pp["p50_us"], "pingpong_mean_us": pp["mean_us"],
                      "iteration_wall_s": [round(w, 3) for w in walls], "us_per_tick_median": round(tick, 1),
                      "ratio_tick_to_pingpong_p50": round(tick / pp["p50_us"], 3),
                      "ratio_tick_to_pingpong_mean": round(tick / pp["mean_us"], 3)})
tick_us = [w / n * 1e6 for w in all_walls]
print(json.dumps({"bench": "lockstep_tick", "dds": dds, "ticks_per_iteration": n, "rounds": rounds,
                  "iterations_per_round": iters, "per_round": per_round,
                  "us_per_tick_median": round(statistics.median(tick_us), 1),
                  "iteration_wall_s_median": round(statistics.median(all_walls), 3),
                  "iteration_wall_s_best": round(min(all_walls), 3),
                  "ratio_median_tick_to_pingpong_p50": round(statistics.median(r["ratio_tick_to_pingpong_p50"] for r in per_round), 3),
                  "ratio_median_tick_to_pingpong_mean": round(statistics.median(r["ratio_tick_to_pingpong_mean"] for r in per_round), 3)}))
print(json.dumps({"bench": "commit", "dds": dds, "commit_ms": [round(r[2] * 1e3, 1) for r in rows],
                  "commit_share_of_iteration": [round(r[2] / r[1], 4) for r in rows]}))
mem = open(f"{T}/memory.log").read()
ctl = open(f"{T}/controller2.log").read()
m = re.findall(r"resume.*?([0-9.]+) ms", mem)
c = re.search(r"restored, \d+ samples, in ([0-9.]+) ms from the request; ([0-9.]+) ms with discovery", ctl)
print(json.dumps({"bench": "resume", "dds": dds, "memory_log": [l for l in mem.splitlines() if "restore" in l.lower()][-1:],
                  "controller_request_to_restored_ms": float(c.group(1)) if c else None,
                  "controller_start_to_restored_ms": float(c.group(2)) if c else None}))
