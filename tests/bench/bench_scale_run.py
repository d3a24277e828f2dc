# The N-pair runs of tests/bench/bench_scale.sh and their rows (scale.csv, scale.md).
import datetime, json, os, re, shutil, signal, sqlite3, statistics, subprocess, sys, time

bin_dir, out, scen, iters, nlist = sys.argv[1:6]
nlist = [int(x) for x in nlist.split()]
netns = os.environ.get("FJM_SCALE_IN_NETNS") == "1"
dds = os.environ.get("FJM_DDS", "")
help_text = subprocess.run([f"{bin_dir}/plant/fjm-plant", "--help"], capture_output=True, text=True).stdout
dds_flag = []
if dds:
    if "--dds" in help_text:
        dds_flag = ["--dds", dds]
    else:
        print(f"bench_scale: FJM_DDS={dds}, but this build's services have no --dds: they speak "
              "Fast DDS (the value is passed on in the environment and recorded)", file=sys.stderr)
vendor = dds if dds_flag else ("fastdds" + (f" (FJM_DDS={dds} ignored)" if dds else ""))
ncores = os.cpu_count()
SIM, MEM = f"{bin_dir}/sim/fjm-sim", f"{bin_dir}/memory/fjm-memory"
PLANT, CTL = f"{bin_dir}/plant/fjm-plant", f"{bin_dir}/controller/fjm-controller"

def load():
    return open("/proc/loadavg").read().split()[0]

def nft(*args):
    return subprocess.run(["nft", *args], capture_output=True, text=True)

# the UDP counters need nft (Debian package nftables); without it the columns stay empty
counting = netns and shutil.which("nft") is not None and nft("list", "tables").returncode == 0
if counting:
    nft("add", "table", "inet", "fjmscale")
    nft("add", "chain", "inet", "fjmscale", "in", "{ type filter hook input priority 0; }")
    nft("add", "rule", "inet", "fjmscale", "in", "udp", "dport", "&", "1", "==", "0", "counter")
    nft("add", "rule", "inet", "fjmscale", "in", "udp", "dport", "&", "1", "==", "1", "counter")

def counters():
    if not counting:
        return None
    txt = nft("list", "chain", "inet", "fjmscale", "in").stdout
    c = [int(x) for x in re.findall(r"counter packets (\d+) bytes \d+", txt)]
    snmp = open("/proc/net/snmp").read().splitlines()
    udp = [l.split() for l in snmp if l.startswith("Udp:")]
    u = dict(zip(udp[0][1:], map(int, udp[1][1:])))
    return {"meta": c[0], "user": c[1], "rcvbuf_errors": u["RcvbufErrors"]}

def scenario_for(i, d):
    text = open(scen).read()
    m = re.search(r"initial_state:\s*\[\s*([-0-9.eE+]+)", text)
    if not m:
        raise SystemExit(f"bench_scale: {scen} has no initial_state: [..] line to vary")
    q1 = float(m.group(1)) + 0.002 * i
    text = text[:m.start(1)] + repr(q1) + text[m.end(1):]
    path = f"{d}/scenario_{i}.yaml"
    open(path, "w").write(text)
    return path

def n_ticks_of(path):  # ticks of an iteration: T / dt + 1 (the scenario's timing)
    text = open(path).read()
    T = float(re.search(r"\bT:\s*([0-9.eE+-]+)", text).group(1))
    dt = float(re.search(r"\bdt:\s*([0-9.eE+-]+)", text).group(1))
    return round(T / dt) + 1

def ms_of(stamp):  # "[HH:MM:SS.mmm]" of the services' logs -> seconds since midnight
    h, m, s = stamp.split(":")
    return int(h) * 3600 + int(m) * 60 + float(s)

def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(p * (len(v) - 1))))]

rows = []
failed = []
for N in nlist:
    d = f"{out}/N{N}"
    os.makedirs(d, exist_ok=True)
    for f in os.listdir(d):
        os.remove(f"{d}/{f}")
    load_before = load()
    runs = [f"scale{N}-{i}" for i in range(N)]
    scens = [scenario_for(i, d) for i in range(N)]
    extra = ["--iterations", iters] if iters else []
    sims = []
    for i, s in enumerate(scens):
        r = subprocess.run([SIM, s, "--json", "-q"] + extra, capture_output=True, text=True, check=True)
        sims.append(r.stdout)
    distinct = len(set(sims))
    c0 = counters()
    logs = []
    def spawn(name, cmd, stdout=None):
        f = open(f"{d}/{name}.log", "w")
        logs.append(f)
        return subprocess.Popen(cmd + dds_flag, stdout=stdout or f, stderr=f)
    t0 = time.time()
    midnight = datetime.datetime.now().replace(hour=0, minute=0, second=0, microsecond=0).timestamp()
    t0_day = t0 - midnight
    # debug: the memory logs when each iteration's summary arrives (the commit latency's parts)
    mem = spawn("memory", [MEM, "--db", f"{d}/h.db", "--log-level", "debug"])
    plants = [spawn(f"plant_{i}", [PLANT, "--scenario", s, "--run-id", r])
              for i, (s, r) in enumerate(zip(scens, runs))]
    jfiles = [open(f"{d}/ctl_{i}.jsonl", "w") for i in range(N)]
    ctls = [spawn(f"controller_{i}", [CTL, "--scenario", s, "--run-id", r, "--json"] + extra,
                  stdout=jfiles[i]) for i, (s, r) in enumerate(zip(scens, runs))]
    cpu = {}
    ends = []
    # A collapse (trials aborted by timeouts again and again) must not hang the benchmark: after
    # FJM_SCALE_TIMEOUT seconds (default 60 + 30 N) the controllers left are stopped (SIGTERM)
    # and the row says how far the pairs got.
    work = max(1.0, len(sims[0].splitlines()) * n_ticks_of(scens[0]) / 15003.0)
    limit = t0 + float(os.environ.get("FJM_SCALE_TIMEOUT", (60 + 30 * N) * work))
    left = {p.pid: i for i, p in enumerate(ctls)}
    timed_out = False
    early = {}
    while left:
        pid, status, ru = os.wait4(-1, os.WNOHANG)
        if pid == 0:
            if time.time() > limit and not timed_out:
                timed_out = True
                failed.append(f"N={N}: {len(left)} controllers not done within {limit - t0:.0f} s (stopped)")
                for q in left:
                    os.kill(q, signal.SIGTERM)
            time.sleep(0.02)
            continue
        if pid not in left:  # a plant or the memory ended early
            early[pid] = ru
            continue
        i = left.pop(pid)
        ends.append(time.time())
        cpu[f"controller_{i}"] = ru.ru_utime + ru.ru_stime
        code = os.waitstatus_to_exitcode(status)
        if code != 0 and not timed_out:
            failed.append(f"N={N}: controller {i} exit {code}")
    t_end = max(ends)
    c1 = counters()
    # UDP receive-buffer drops per process (the sockets' drop counters, /proc/net/udp, by inode)
    drops = {}
    if netns:
        sock = {}
        for l in open("/proc/net/udp").read().splitlines()[1:]:
            f = l.split()
            sock[f[9]] = int(f[-1])
        for name, p in ([("memory", mem)] + [(f"plant_{i}", p) for i, p in enumerate(plants)]):
            n = 0
            for fd in os.listdir(f"/proc/{p.pid}/fd"):
                try:
                    link = os.readlink(f"/proc/{p.pid}/fd/{fd}")
                except OSError:
                    continue
                if link.startswith("socket:["):
                    n += sock.get(link[8:-1], 0)
            drops[name] = n
    load_after = load()
    # SIGTERM, then SIGKILL after 10 s: Fast DDS 2.9.1 can deadlock while a participant is
    # deleted and a remote one is removed at once (seen once in a plant: a lock-order cycle
    # between StatefulWriter::matched_reader_remove, the heartbeat event and PDP).
    hung = []
    for name, p in [(f"plant_{i}", p) for i, p in enumerate(plants)] + [("memory", mem)]:
        p.send_signal(signal.SIGTERM)
    for name, p in [(f"plant_{i}", p) for i, p in enumerate(plants)] + [("memory", mem)]:
        give_up = time.time() + 10
        while p.pid not in early:
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.time() > give_up:
                hung.append(name)
                p.kill()
                _, status, ru = os.wait4(p.pid, 0)
                break
            time.sleep(0.02)
        ru = early.get(p.pid, ru)
        cpu[name] = ru.ru_utime + ru.ru_stime
    if hung:
        print(f"bench_scale: N={N}: {', '.join(hung)} did not exit within 10 s of SIGTERM (killed)",
              file=sys.stderr)
    for f in logs + jfiles:
        f.close()

    json_ok = 0
    for i in range(N):
        got = open(f"{d}/ctl_{i}.jsonl").read()
        open(f"{d}/sim_{i}.jsonl", "w").write(sims[i])
        if got == sims[i] and got:
            json_ok += 1
        elif not sims[i].startswith(got):  # a stopped pair: its lines so far must be sim's
            failed.append(f"N={N}: pair {i} JSON differs from fjm-sim ({d}/ctl_{i}.jsonl)")

    db = sqlite3.connect(f"{d}/h.db")
    n_ticks = {r: t + 1 for r, t in db.execute("SELECT run_id, n_ticks FROM runs")}
    tick_us, pair_rate = [], []
    ticks_total = 0
    stored = {}
    for r in runs:
        its = db.execute("SELECT wall_time_s, commit_time_s FROM iterations WHERE run_id = ?", (r,)).fetchall()
        stored[r] = len(its)
        if not its:
            continue
        n = n_ticks[r]
        tick_us += [w / n * 1e6 for w, _ in its]
        ticks_total += n * len(its)
        pair_rate.append(n * len(its) / sum(w for w, _ in its))
    db.close()

    commit_ms, first_trial, foreign_plant, foreign_ctl, restarts = [], [], [], [], 0
    for i in range(N):
        log = open(f"{d}/controller_{i}.log").read()
        commit_ms += [float(x) for x in re.findall(r"committed \(\d+ samples\) in ([0-9.]+) ms after the trial", log)]
        m = re.search(r"ignored plant states: (\d+) of other runs", log)
        foreign_ctl.append(int(m.group(1)) if m else 0)
        restarts += log.count("aborting the trial and starting iteration")
        plog = open(f"{d}/plant_{i}.log").read()
        m = re.search(r"plant stops; ignored samples: (\d+) of other runs", plog)
        foreign_plant.append(int(m.group(1)) if m else 0)
        m = re.search(r"\[(\d\d:\d\d:\d\d\.\d+)\] \[fjm-plant\] \[info\] iteration 0 started", plog)
        if m:
            first_trial.append(ms_of(m.group(1)) - t0_day)
    mlog = open(f"{d}/memory.log").read()
    # the memory's SQLite commit (transaction and COMMIT), and from the summary's arrival to it
    sql_ms, arrive_ms = [], []
    summary_at = {}
    for l in mlog.splitlines():
        m = re.match(r"\[([0-9:.]+)\] .*run '([^']+)' iteration (\d+): summary", l)
        if m:
            summary_at[(m.group(2), m.group(3))] = ms_of(m.group(1))
        m = re.match(r"\[([0-9:.]+)\] .*run '([^']+)' iteration (\d+) committed: .* commit ([0-9.]+) ms", l)
        if m:
            sql_ms.append(float(m.group(4)))
            if (m.group(2), m.group(3)) in summary_at:
                arrive_ms.append((ms_of(m.group(1)) - summary_at[(m.group(2), m.group(3))]) * 1e3)
    m = re.search(r"(\d+) samples dropped because the worker's queue was full", mlog)
    dropped = int(m.group(1)) if m else 0
    makespan = t_end - t0
    cpu_total = sum(cpu.values())
    if not tick_us:
        tick_us, pair_rate = [float("nan")], [0.0]
    row = {
        "N": N, "vendor": vendor, "load_before": load_before, "load_after": load_after,
        "pairs_json_ok": json_ok, "distinct_scenarios": distinct,
        "iterations_stored": sum(stored.values()),
        "iterations_planned": sum(len(x.splitlines()) for x in sims), "timed_out": int(timed_out),
        "tick_us_median": statistics.median(tick_us), "tick_us_max": max(tick_us),
        "pair_ticks_per_s_median": statistics.median(pair_rate),
        "total_ticks_per_s": sum(pair_rate), "total_ticks_per_s_makespan": ticks_total / makespan,
        "commit_ms_median": statistics.median(commit_ms) if commit_ms else float("nan"),
        "commit_ms_max": max(commit_ms) if commit_ms else float("nan"),
        "sqlite_commit_ms_median": statistics.median(sql_ms) if sql_ms else float("nan"),
        "sqlite_commit_ms_max": max(sql_ms) if sql_ms else float("nan"),
        "memory_summary_to_commit_ms_median": statistics.median(arrive_ms) if arrive_ms else float("nan"),
        "startup_s_median": statistics.median(first_trial) if first_trial else float("nan"),
        "startup_s_max": max(first_trial) if first_trial else float("nan"),
        "makespan_s": makespan,
        "cpu_s_plants": sum(v for k, v in cpu.items() if k.startswith("plant")),
        "cpu_s_controllers": sum(v for k, v in cpu.items() if k.startswith("controller")),
        "cpu_s_memory": cpu.get("memory", float("nan")),
        "cpu_share_of_cores": cpu_total / (makespan * ncores),
        "cpu_us_per_tick": cpu_total / ticks_total * 1e6 if ticks_total else float("nan"),
        "foreign_per_plant_median": statistics.median(foreign_plant),
        "foreign_per_controller_median": statistics.median(foreign_ctl),
        "restarted_trials": restarts, "memory_dropped": dropped, "hung_at_exit": len(hung),
    }
    if c0 and c1:
        row["datagrams_meta"] = c1["meta"] - c0["meta"]
        row["datagrams_user"] = c1["user"] - c0["user"]
        row["datagrams_user_per_tick"] = row["datagrams_user"] / ticks_total if ticks_total else float("nan")
        row["rcvbuf_errors"] = c1["rcvbuf_errors"] - c0["rcvbuf_errors"]
        row["rcvbuf_drops_memory"] = drops.get("memory", 0)
        row["rcvbuf_drops_plants"] = sum(v for k, v in drops.items() if k.startswith("plant"))
    rows.append(row)
    print(json.dumps({k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()}), flush=True)

keys = list(dict.fromkeys(k for r in rows for k in r))
with open(f"{out}/scale.csv", "w") as f:
    f.write(",".join(keys) + "\n")
    for r in rows:
        f.write(",".join(f"{r.get(k, ''):.6g}" if isinstance(r.get(k), float) else str(r.get(k, "")) for k in keys) + "\n")

base = rows[0]
cols = [("N", "N", "{}"), ("load", None, None), ("tick us median (x N=%d)" % base["N"], "tick_us_median", "{:.0f}"),
        ("tick us max", "tick_us_max", "{:.0f}"), ("total ticks/s", "total_ticks_per_s", "{:.0f}"),
        ("ticks/s makespan", "total_ticks_per_s_makespan", "{:.0f}"),
        ("commit ms median / max", None, None), ("SQLite ms median", "sqlite_commit_ms_median", "{:.1f}"),
        ("start-up s", "startup_s_max", "{:.2f}"), ("CPU us/tick", "cpu_us_per_tick", "{:.0f}"),
        ("share of cores", "cpu_share_of_cores", "{:.0%}"),
        ("CPU s plants/ctl/mem", None, None), ("foreign per plant", "foreign_per_plant_median", "{:.0f}"),
        ("user datagrams/tick", "datagrams_user_per_tick", "{:.1f}"),
        ("UDP rcvbuf drops", "rcvbuf_errors", "{}"), ("trials restarted", "restarted_trials", "{}"),
        ("iterations stored", None, None), ("JSON == sim", None, None)]
lines = ["| " + " | ".join(c[0] for c in cols) + " |", "|" + "---|" * len(cols)]
for r in rows:
    cells = []
    for title, key, fmt in cols:
        if title == "load":
            cells.append(f"{r['load_before']} -> {r['load_after']}")
        elif title.startswith("tick us median"):
            cells.append(f"{r['tick_us_median']:.0f} ({r['tick_us_median'] / base['tick_us_median']:.2f}x)")
        elif title.startswith("commit ms"):
            cells.append(f"{r['commit_ms_median']:.1f} / {r['commit_ms_max']:.1f}")
        elif title.startswith("CPU s"):
            cells.append(f"{r['cpu_s_plants']:.1f} / {r['cpu_s_controllers']:.1f} / {r['cpu_s_memory']:.1f}")
        elif title.startswith("iterations stored"):
            cells.append(f"{r['iterations_stored']}/{r['iterations_planned']}" + (" (stopped)" if r["timed_out"] else ""))
        elif title.startswith("JSON"):
            cells.append(f"{r['pairs_json_ok']}/{r['N']}")
        elif key in r:
            cells.append(fmt.format(r[key]))
        else:
            cells.append("-")
    lines.append("| " + " | ".join(cells) + " |")
note = (f"Scenario {os.path.basename(scen)}{' (' + iters + ' iterations)' if iters else ''}, vendor {vendor}, "
        f"{ncores} cores, {'own network namespace' if netns else 'host network'}; "
        f"load = 1-min load average before -> after each N.")
open(f"{out}/scale.md", "w").write(note + "\n\n" + "\n".join(lines) + "\n")
print(note)
print("\n".join(lines))
if failed:
    print("FAILED:\n  " + "\n  ".join(failed), file=sys.stderr)
    sys.exit(1)
