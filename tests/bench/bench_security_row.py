# One JSON line of tests/bench/bench_security.sh: a run's wall and CPU time per tick.
import json, sqlite3, sys
db, name, t0, t1 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
cpu = float(sys.argv[5]) + float(sys.argv[6])
rnd = int(sys.argv[7])
c = sqlite3.connect(db)
wall, = c.execute("SELECT wall_time_s FROM iterations WHERE run_id='bench' AND iteration=0").fetchone()
n = c.execute("SELECT n_ticks FROM runs WHERE run_id='bench'").fetchone()[0] + 1
print(json.dumps({"bench": "security_lockstep", "config": name, "round": rnd, "ticks": n,
                  "iteration_wall_s": round(wall, 3), "us_per_tick": round(wall / n * 1e6, 1),
                  "controller_process_s": round(t1 - t0, 2),
                  "cpu_us_per_tick": round(cpu / n * 1e6, 1)}))
