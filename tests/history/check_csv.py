# Part of tests/history/history_db.sh: FILE has HEADER, ROWS data rows, and numbers (or nan) only.
import math, sys
path, header, rows = sys.argv[1], sys.argv[2], int(sys.argv[3])
lines = open(path).read().split("\n")
assert lines[-1] == "", "no final newline"
lines = lines[:-1]
assert lines[0] == header, "header: " + lines[0]
assert len(lines) - 1 == rows, "%d data rows, expected %d" % (len(lines) - 1, rows)
ncol = header.count(",") + 1
for i, l in enumerate(lines[1:]):
    cells = l.split(",")
    assert len(cells) == ncol, "row %d: %d cells" % (i, len(cells))
    for c in cells:
        v = float(c)  # raises on anything that is not a number, inf or nan
        assert c == "nan" or not math.isnan(v), c
    assert int(cells[0]) >= 0
