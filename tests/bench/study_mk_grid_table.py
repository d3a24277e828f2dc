# The table of tests/bench/study_mk_grid.sh from the CSV files in the current directory:
# exact.csv (the exact-model paper law), s0.csv .. s<N-1>.csv and their .name files.
#   python3 study_mk_grid_table.py N ITERATIONS
import csv, statistics, sys
last = int(sys.argv[2]) - 1
def load(p):
    rows = {}
    for r in csv.DictReader(open(p)):
        rows.setdefault(int(r['case']), []).append((int(r['k']), float(r['J']), r['status'] == 'aborted'))
    out = {}
    for c, v in rows.items():
        ab = [k for k, J, a in v if a]
        out[c] = dict(ab=ab, J=dict((k, J) for k, J, a in v))
    return out
ex = load('exact.csv')
held = [c for c in sorted(ex) if all(k == 0 for k in ex[c]['ab'])]
print('exact-model paper law: no abort from k = 1 on %d of %d plants; k = 0 aborts on %d of them'
      % (len(held), len(ex), sum(0 in ex[c]['ab'] for c in held)))
print('| configuration | held from k = 1 (of %d) | k = 0 aborts (of %d) | J(%d) / exact-model law\'s J(%d), median (max) | no abort at any k (of %d) |'
      % (len(held), len(held), last, last, len(held)))
print('|---|---|---|---|---|')
for i in range(int(sys.argv[1])):
    sc = load('s%d.csv' % i)
    name = open('s%d.name' % i).read().strip()
    h1 = sum(all(k == 0 for k in sc[c]['ab']) for c in held)
    a0 = sum(0 in sc[c]['ab'] for c in held)
    none = sum(not sc[c]['ab'] for c in held)
    r = [sc[c]['J'][last] / ex[c]['J'][last] for c in held]
    print('| %s | %d | %d | %.3g (%.3g) | %d |' % (name, h1, a0, statistics.median(r), max(r), none))
