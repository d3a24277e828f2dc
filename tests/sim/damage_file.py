# Part of tests/sim/bad_input.sh: overwrites 8 x 64 bytes of FILE with seeded random bytes.
import random, sys
path = sys.argv[1]
data = bytearray(open(path, "rb").read())
rng = random.Random(10)
for _ in range(8):
    at = rng.randrange(0, len(data) - 64)
    data[at:at + 64] = bytes(rng.randrange(256) for _ in range(64))
open(path, "wb").write(data)
