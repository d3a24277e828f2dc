# The table of tests/bench/study_model_error.sh, from the CSV and JSON files in the current directory.
import csv, json
def summ(rs):
    return dict(ab=[k for k, J, a in rs if a], J9=[J for k, J, a in rs if k == 9][0])
def from_csv(p):
    rows = {}
    for r in csv.DictReader(open(p)):
        rows.setdefault(int(r['case']), []).append((int(r['k']), float(r['J']), r['status'] == 'aborted'))
    return {c: summ(v) for c, v in rows.items()}
out, tot = [], dict(held=0, goal=0, no_abort_from_k1=0, no_abort_k0=0, exact_no_abort_k0=0)
fmt = lambda a: 'none' if not a else ('k=%d..%d (%d)' % (a[0], a[-1], len(a)) if len(a) > 1 else 'k=%d' % a[0])
def line(name, ex, rb):
    exh = all(k == 0 for k in ex['ab']); rb1 = all(k == 0 for k in rb['ab'])
    ratio = rb['J9'] / ex['J9']; goal = exh and rb1 and ratio <= 2
    if exh:
        tot['held'] += 1; tot['goal'] += goal; tot['no_abort_from_k1'] += rb1
        tot['no_abort_k0'] += 0 not in rb['ab']; tot['exact_no_abort_k0'] += 0 not in ex['ab']
    out.append('| %s | %s | %.3e | %s | %.3e | %.3f | %s |' % (name, fmt(ex['ab']), ex['J9'], fmt(rb['ab']), rb['J9'], ratio,
               'yes' if goal else ('n/a' if not exh else 'NO')))
V = ["-20%", "-10%", "-5%", "-2.5%", "+2.5%", "+5%", "+10%", "+20%"]
for k in "MKILJ":
    ex, rb = from_csv('ex_%s.csv' % k), from_csv('rob_%s.csv' % k)
    for c in sorted(ex): line('%s %s' % (k, V[c]), ex[c], rb[c])
rb = from_csv('rob_rand.csv')
for c in sorted(rb):
    js = [json.loads(l) for l in open('exj/case_%05d.jsonl' % c)]
    line('rand%02d' % c, summ([(j['iteration'], j['J'], j.get('abort_tick', -1) >= 0) for j in js]), rb[c])
print('| plant | exact-model paper law: aborts | J(9) | scenario: aborts | J(9) | ratio | goal |')
print('|---|---|---|---|---|---|---|')
print('\n'.join(out))
print(tot)
