# Part of tests/sim/bad_input.sh: prints SCENARIO with initial_state[INDEX] = VALUE.
import re, sys
text = open(sys.argv[1]).read()
m = re.search(r"initial_state: \[([^\]]*)\]", text)
v = [s.strip() for s in m.group(1).split(",")]
v[int(sys.argv[2])] = sys.argv[3]
print(text[:m.start(1)] + ", ".join(v) + text[m.end(1):], end="")
