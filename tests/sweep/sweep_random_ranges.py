# Part of tests/sweep/sweep_cli.sh: the --random cases stay within their spreads.
import csv, sys
for r in csv.DictReader(open(sys.argv[1])):
    M, K, q = float(r["plant.M"]), float(r["plant.K"]), float(r["plant.initial_state[0]"])
    assert 1.98 <= M < 2.02 and 9.9 <= K < 10.1 and 0.49 <= q < 0.51, r
