# Part of tests/sim/history_sim_db.sh: A and B have the same lines and keys, integers and booleans equal, reals within 1e-9.
import json, math, sys
a = [json.loads(l) for l in open(sys.argv[1])]; b = [json.loads(l) for l in open(sys.argv[2])]
def close(x, y, path):
    if isinstance(x, dict):
        assert isinstance(y, dict) and x.keys() == y.keys(), path
        for k in x: close(x[k], y[k], path + "." + k)
    elif isinstance(x, list):
        assert isinstance(y, list) and len(x) == len(y), path
        for i, (u, v) in enumerate(zip(x, y)): close(u, v, "%s[%d]" % (path, i))
    elif isinstance(x, float) or isinstance(y, float):
        assert math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-12), "%s: %r != %r" % (path, x, y)
    else:
        assert x == y, "%s: %r != %r" % (path, x, y)
assert len(a) == len(b), "%d != %d lines" % (len(a), len(b))
for i, (x, y) in enumerate(zip(a, b)): close(x, y, "line %d" % (i + 1))
