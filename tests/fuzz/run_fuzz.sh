#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang-14, ASan + UBSan) in their own build directory
# and runs each for SECONDS (default 60) from the committed seed corpora. Prints the executions
# per target; exits 1 if any target found a crash (its reproducer is in
# $BUILD/fuzz-artifacts/<target>/: minimise it with `<target> -minimize_crash=1 -runs=10000 FILE`
# and commit it under tests/fuzz/crashes/<target>/).
#
#   tests/fuzz/run_fuzz.sh [SECONDS]
#   env: FJM_FUZZ_BUILD (build dir, default build-fuzz), FJM_FUZZ_TARGETS (default: all five),
#        FJM_FUZZ_JOBS (build jobs, default 2), FJM_FUZZ_STRICT=1 (extra oracles, see the
#        targets), FJM_FUZZ_SEED (libFuzzer -seed; default 0 = random), FJM_FUZZ_REPLAY=1 (only replay the committed corpora and crashes/, no fuzzing)
# Needs: clang-14 libclang-rt-14-dev (libFuzzer, the sanitizer runtimes), plus the project's
# build dependencies (Fast DDS, fastcdr, fastddsgen, yaml-cpp, SQLiteCpp, spdlog, Eigen).
set -euo pipefail

SECONDS_PER_TARGET=${1:-60}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${FJM_FUZZ_BUILD:-$ROOT/build-fuzz}
JOBS=${FJM_FUZZ_JOBS:-2}
TARGETS=${FJM_FUZZ_TARGETS:-"fuzz_scenario fuzz_store fuzz_memory_node fuzz_controller_node fuzz_plant_node"}
FUZZ=$ROOT/tests/fuzz

t0=$(date +%s)
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
CC=clang-14 CXX=clang++-14 cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFJM_BUILD_FUZZ=ON -DFJM_BUILD_TESTS=OFF -DFJM_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
# shellcheck disable=SC2086
cmake --build "$BUILD" -j"$JOBS" --target $TARGETS >"$BUILD/fuzz-build.log" 2>&1 \
  || { tail -40 "$BUILD/fuzz-build.log"; echo "run_fuzz: build failed"; exit 2; }
t1=$(date +%s)
echo "run_fuzz: build $((t1 - t0)) s"

# Seed directories per target (read-only; new inputs go into the work corpus).
seeds_of() {
  case $1 in
    fuzz_scenario) echo "$FUZZ/corpus/scenario $ROOT/deploy/scenarios $ROOT/tests/golden $ROOT/tests/fixtures/history_v1" ;;
    fuzz_store) echo "$FUZZ/corpus/store" ;;
    fuzz_memory_node) echo "$FUZZ/corpus/memory_node" ;;
    fuzz_controller_node) echo "$FUZZ/corpus/controller_node" ;;
    fuzz_plant_node) echo "$FUZZ/corpus/plant_node" ;;
  esac
}
# Only the files the target understands (the scenario dirs also hold .md/.jsonl/.db files).
filtered_seeds() {
  local target=$1 dir out=$BUILD/fuzz-seeds/$1
  rm -rf "$out"; mkdir -p "$out"
  for dir in $(seeds_of "$target"); do
    [ -d "$dir" ] || continue
    if [ "$target" = fuzz_scenario ]; then
      find "$dir" -maxdepth 1 -type f \( -name '*.yaml' -o -name '*.yml' \) -exec cp {} "$out/" \;
      find "$dir" -maxdepth 1 -type f ! -name '*.*' -exec cp {} "$out/" \;
    else
      find "$dir" -maxdepth 1 -type f -exec cp {} "$out/" \;
    fi
  done
  echo "$out"
}

status=0
declare -A EXECS
for t in $TARGETS; do
  seeds=$(filtered_seeds "$t")
  work=$BUILD/fuzz-corpus/$t
  art=$BUILD/fuzz-artifacts/$t
  mkdir -p "$work" "$art"
  log=$BUILD/fuzz-$t.log
  # Committed crash reproducers must not crash any more.
  # (strict-*: with FJM_FUZZ_STRICT=1, the extra oracles.)
  for f in "$FUZZ/crashes/$t"/*; do
    [ -f "$f" ] || continue
    strict=${FJM_FUZZ_STRICT:-0}
    case $(basename "$f") in strict-*) strict=1 ;; esac
    if ! FJM_FUZZ_STRICT=$strict "$BUILD/tests/fuzz/$t" -runs=1 -timeout=10 "$f" \
        >"$BUILD/fuzz-$t-crashes.log" 2>&1; then
      echo "run_fuzz: $t: committed reproducer $(basename "$f") still fails"
      grep -m1 -E 'ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error|fuzz oracle failed' \
        "$BUILD/fuzz-$t-crashes.log" | sed 's/^/    /' || true
      status=1
    fi
  done
  if [ "${FJM_FUZZ_REPLAY:-0}" = 1 ]; then
    args=(-runs=0)
  else
    # FJM_FUZZ_SEED: libFuzzer's -seed (default 0: a random seed, printed in the log).
    args=(-max_total_time="$SECONDS_PER_TARGET" -use_value_profile=1 -seed="${FJM_FUZZ_SEED:-0}")
  fi
  if [ "$t" = fuzz_scenario ]; then args+=(-dict="$FUZZ/scenario.dict"); fi
  set +e
  "$BUILD/tests/fuzz/$t" "${args[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$art/" "$work" "$seeds" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  EXECS[$t]=${execs:-?}
  if [ $rc -ne 0 ]; then
    status=1
    echo "run_fuzz: $t: CRASH (exit $rc) after ${execs:-?} executions; reproducer(s):"
    ls "$art"
    grep -m1 -E 'ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error|fuzz oracle failed' "$log" || true
    echo "  log: $log"
  else
    if [ "${FJM_FUZZ_REPLAY:-0}" = 1 ]; then
      echo "run_fuzz: $t: ${execs:-?} committed inputs replayed, no crash"
    else
      echo "run_fuzz: $t: ${execs:-?} executions in ${SECONDS_PER_TARGET} s, corpus $(ls "$work" | wc -l) files, no crash"
    fi
  fi
done
t2=$(date +%s)
echo "run_fuzz: fuzzing $((t2 - t1)) s, total $((t2 - t0)) s"
exit $status
