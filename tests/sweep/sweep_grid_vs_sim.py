# Part of tests/sweep/sweep_cli.sh: the 3 x 3 grid CSV equals fjm-sim on every case and iteration.
import csv, json, math, re, subprocess, sys
T, sim = sys.argv[1], sys.argv[2]
base = open(T + "/base.yaml").read()
rows = list(csv.DictReader(open(T + "/grid.csv")))
Ms, kcs = ["1.99", "2.0", "2.01"], ["0.01", "0.03", "0.05"]
aborted = 0
for case in range(9):
    M, kc = Ms[case // 3], kcs[case % 3]
    text, n1 = re.subn(r"(?m)^  M: 2\.0\b", "  M: " + M, base, count=1)
    text, n2 = re.subn(r"(?m)^  kc: 0\.07\b", "  kc: " + kc, text, count=1)
    assert n1 == 1 and n2 == 1
    path = "%s/case%d.yaml" % (T, case)
    open(path, "w").write(text)
    out = subprocess.run([sim, path, "--json", "--iterations", "2", "-q"], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    mine = [r for r in rows if r["case"] == str(case)]
    assert len(out) == 2 and len(mine) == 2, (case, out, mine)
    for k, (line, r) in enumerate(zip(out, mine)):
        j = json.loads(line)
        th = 0.0
        for x in j["theta_T"]:
            th += x * x
        want = {"plant.M": M, "controller.kc": kc, "k": str(k), "J": repr(j["J"]),
                "violated": "1" if j["violated"] else "0",
                "abort_tick": str(j.get("abort_tick", -1)), "delta_T": repr(j["delta_T"]),
                "theta_T_norm": repr(math.sqrt(th)),
                "max_abs_e1_after_Ts": repr(j["max_abs_e1_after_Ts"]),
                "status": "aborted" if "abort_tick" in j else "ok"}
        for key, v in want.items():
            if r[key] != v:
                sys.exit("case %d k %d %s: fjm-sweep %s, fjm-sim %s" % (case, k, key, r[key], v))
        aborted += "abort_tick" in j
assert aborted > 0 and aborted < 18, aborted  # both outcomes compared
print("ok: 3 x 3 grid equal to fjm-sim on every case and iteration (%d of 18 aborted)" % aborted)
