#!/usr/bin/env bash
# The core's results do not depend on the host CPU (fjm/core/fastmath.hpp): glibc's libm picks FMA,
# AVX or SSE2 code for exp, sin, tanh by CPU at run time, and those variants round differently in
# the last bits (the core's calls to libm did: 19 of 20 scenarios differed). fjm-sim runs the
# scenarios below as the CPU selects and with glibc told to use its SSE2 code
# (GLIBC_TUNABLES), and the JSON lines must be byte for byte the same. Where the CPU has no FMA
# both runs take the same code and the test says so.
FJM_BIN=${FJM_BIN:-.} FJM_SRC=${FJM_SRC:?}
source "$FJM_SRC/tests/services/lib.sh"
SIM=${FJM_SIM:-$FJM_BIN/sim/fjm-sim}
[ -x "$SIM" ] || fail "no fjm-sim at $SIM"
grep -qw fma /proc/cpuinfo || note "this CPU has no FMA: glibc uses its SSE2 code in both runs (nothing to tell apart)"
n=0
# The shipped and golden scenarios, and the test scenarios with sensor noise and initial drift
# (their Box-Muller draws use fm::log and fm::sincos).
for f in "$FJM_SRC"/deploy/scenarios/*.yaml "$FJM_SRC"/tests/golden/*.yaml \
  "$FJM_SRC"/tests/services/short_m1_T1_{all,sensors}.yaml "$FJM_SRC"/tests/services/short_m1_options.yaml; do
  "$SIM" "$f" --json -q >"$T/native.jsonl" || fail "$f: fjm-sim exit $?"
  GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2,-AVX "$SIM" "$f" --json -q >"$T/sse2.jsonl" \
    || fail "$f: fjm-sim (SSE2 libm) exit $?"
  cmp -s "$T/native.jsonl" "$T/sse2.jsonl" || fail "$(basename "$f"): results differ between libm variants"
  n=$((n + 1))
done
[ $n -ge 23 ] || fail "only $n scenarios found"
note "ok: $n scenarios, the same bytes with glibc's native and SSE2 libm"
