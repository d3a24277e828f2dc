#!/usr/bin/env bash
# Benchmarks of the distributed services (not a test: prints JSON lines, asserts nothing).
#   bash tests/bench/bench_services.sh [BUILD_DIR]
# - lockstep tick, per DDS vendor (FJM_BENCH_VENDORS="fastdds cyclonedds"): wall time per tick of
#   paper M1 iterations (30 001 ticks, dt = 0.2 ms), next to a raw ping-pong of the same vendor,
#   payload and QoS (both ends answering from the listener), in FJM_BENCH_ROUNDS (3) interleaved
#   rounds, and their ratio per round (the median of the rounds' ratios is the figure); and the
#   raw ping-pong across vendors;
# - commit time per iteration (the memory's SQLite transaction) against the iteration's wall time;
# - resume load time (memory: DB read + publish; controller: request to restored trajectory);
# - late-command rate of fjm-plant --realtime at 5 kHz (dt = 0.2 ms) and 1 kHz (dt = 1 ms).
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$top/build}
bin=$build/services
export FJM_DOMAIN=${FJM_DOMAIN:-$((20 + $$ % 60))}
export FJM_QOS_PROFILE=$top/deploy/qos/fjm_fastdds_profiles.xml
pp_domain=${FJM_BENCH_PINGPONG_DOMAIN:-$((FJM_DOMAIN + 100))}  # the raw ping-pong's domain
T=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$T"; }
trap cleanup EXIT
scen=$top/deploy/scenarios/paper_m1_kc0.07.yaml
iters=${FJM_BENCH_ITERATIONS:-3}

# 1-3 once per DDS vendor (FJM_BENCH_VENDORS, default "cyclonedds fastdds"; the services' --dds):
# the raw ping-pong of that vendor, then the lockstep iterations on it, in the same run. The
# memory of the last vendor (Fast DDS by default) stays up for 4.
vendors=${FJM_BENCH_VENDORS:-cyclonedds fastdds}
# "cyclonedds+shm" in FJM_BENCH_VENDORS: Cyclone with deploy/cyclonedds_shm.xml (the per-tick pair
# over iceoryx shared memory); needs iox-roudi (Debian package iceoryx): a RouDi already running
# is used, else one is started for the benchmark and stopped at its end (RouDi is one per host).
roudi=""
if [[ " $vendors " == *" cyclonedds+shm "* ]] && ! pgrep -x iox-roudi >/dev/null; then
  iox-roudi >"$T/roudi.log" 2>&1 & roudi=$!
  for _ in $(seq 100); do grep -q "RouDi is ready" "$T/roudi.log" && break; sleep 0.05; done
  pids+=($roudi)
fi
# Cross-vendor raw ping-pong (ping on one vendor, pong on the other), when both are benchmarked.
if [[ " $vendors " == *" fastdds "* && " $vendors " == *" cyclonedds "* ]]; then
  for pair in "fastdds cyclonedds" "cyclonedds fastdds"; do
    set -- $pair
    "$bin/bench_pingpong/fjm-bench-pingpong" --profile "$FJM_QOS_PROFILE" --ping-callback --n 20000 \
      --domain "$pp_domain" --dds "$1" --pong-dds "$2"
  done
fi
mem_pid=
for vendor in $vendors; do
dds=${vendor%+shm}
export FJM_DDS=$dds
pp_config=()
if [ "$vendor" != "$dds" ]; then
  export CYCLONEDDS_URI=file://$top/deploy/cyclonedds_shm.xml
  pp_config=(--cyclone-config "$CYCLONEDDS_URI")
else
  unset CYCLONEDDS_URI
fi
# One memory at a time: the previous vendor's would answer this vendor's controller too.
if [ -n "$mem_pid" ]; then kill "$mem_pid"; wait "$mem_pid" 2>/dev/null || true; fi
rm -f "$T/b.db"
rounds=${FJM_BENCH_ROUNDS:-3}
# 1-2 in FJM_BENCH_ROUNDS (3) rounds, interleaved: the raw ping-pong (same payload, and the
# services' QoS of the two topics: --qos services; both sides answering from the listener), then
# the lockstep iterations on a run id of their own. Each round's ratio compares figures taken a
# few seconds apart (the machine's speed drifts by tens of percent over minutes here).
"$bin/memory/fjm-memory" --db "$T/b.db" >"$T/memory.log" 2>&1 & pids+=($!); mem_pid=$!
for round in $(seq 1 "$rounds"); do
  "$bin/bench_pingpong/fjm-bench-pingpong" --profile "$FJM_QOS_PROFILE" --ping-callback --n 20000 \
    --domain "$pp_domain" --dds "$dds" --qos services "${pp_config[@]}" | grep '^{"bench"' >"$T/pingpong-$round.json"
  cat "$T/pingpong-$round.json"
  "$bin/plant/fjm-plant" --scenario "$scen" --run-id "bench-$round" >"$T/plant.log" 2>&1 & pids+=($!)
  "$bin/controller/fjm-controller" --scenario "$scen" --run-id "bench-$round" --iterations "$iters" --json \
    >"$T/ctl.jsonl" 2>"$T/controller.log"
  [ "$round" = "$rounds" ] && break
  kill "${pids[-1]}"; wait "${pids[-1]}" 2>/dev/null || true
done
# 3. resume: one more iteration on the last round's run id.
"$bin/controller/fjm-controller" --scenario "$scen" --run-id "bench-$rounds" --iterations $((iters + 1)) \
  >/dev/null 2>"$T/controller2.log"
kill "${pids[-1]}"; wait "${pids[-1]}" 2>/dev/null || true
python3 "$top/tests/bench/bench_services_report.py" "$T" "$iters" "$vendor" "$rounds"
done
unset FJM_DDS CYCLONEDDS_URI

# 4. realtime plant at 5 kHz and 1 kHz (one 6 s iteration each).
sed 's/dt: 0.0002/dt: 0.001/' "$scen" >"$T/paper_1khz.yaml"
for s in "$scen:5kHz" "$T/paper_1khz.yaml:1kHz"; do
  f=${s%:*}; rate=${s##*:}
  "$bin/plant/fjm-plant" --scenario "$f" --run-id "rt-$rate" --realtime >"$T/rt-$rate.log" 2>&1 & p=$!
  "$bin/controller/fjm-controller" --scenario "$f" --run-id "rt-$rate" --iterations 1 --new-run \
    >/dev/null 2>"$T/rt-ctl-$rate.log" || true
  kill $p; wait $p 2>/dev/null || true
  line=$(grep -o "iteration 0 done: .*" "$T/rt-$rate.log" || echo "no result")
  late=$(echo "$line" | sed -n 's/.* \([0-9]*\) late commands (\([0-9.]*\)%).*/\1 \2/p')
  echo "{\"bench\": \"realtime_late_commands\", \"rate\": \"$rate\", \"plant\": \"$line\", \"late\": ${late% *}, \"late_percent\": ${late#* }}"
done
