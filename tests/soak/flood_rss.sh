#!/usr/bin/env bash
# A flood of junk samples at every service during a run (tests/soak/fjm_flood.cpp: other run ids,
# stale attempts, iterations out of range, non-finite numbers, the largest bounded learning
# chunks): each service's RSS stays below 64 MB, the junk is counted by the services'
# filters, and the run's history still equals fjm-sim's. Prints the RSS of each service before
# and after the flood (and its peak, VmHWM).
#   env: FJM_FLOOD_COUNT (junk samples per service, default 20000), FJM_FLOOD (the fjm-flood binary)
source "$(dirname "$0")/../services/lib.sh"
FLOOD=${FJM_FLOOD:-$FJM_BIN/../tests/soak/fjm-flood}
COUNT=${FJM_FLOOD_COUNT:-20000}
LIMIT_KB=$((64 * 1024))
[ -x "$FLOOD" ] || fail "no fjm-flood at $FLOOD"
SC=$T/flood.yaml
sed -E "s/^( *iterations:).*/\1 8/" "$SHORT" >"$SC"
"$SIM" "$SC" --json -q >"$T/sim.jsonl"

rss() { awk '/^VmRSS/ {r=$2} /^VmHWM/ {h=$2} END {print r, h}' "/proc/$1/status"; }
start memory "$MEMORY" --db "$T/h.db"
start plant "$PLANT" --scenario "$SC" --run-id flood
"$CONTROLLER" --scenario "$SC" --run-id flood --json >"$T/ctl.jsonl" 2>"$T/controller.log" &
PID_controller=$!
PIDS+=($PID_controller)
wait_log "$T/plant.log" "iteration 1 started"
declare -A before
for s in memory plant controller; do p=PID_$s; before[$s]=$(rss "${!p}"); done
note "flooding: $COUNT junk samples per service"
for target in plant controller memory; do
  "$FLOOD" --domain "$FJM_DOMAIN" --profile "$FJM_QOS_PROFILE" --target $target --run-id flood \
    --count "$COUNT" --seed 7 >"$T/flood_$target.log" 2>&1 &
done
wait_flood() { local j; for j in $(jobs -p); do [ "$j" = "$PID_controller" ] || [ "$j" = "$PID_memory" ] || [ "$j" = "$PID_plant" ] || wait "$j"; done; }
wait_flood
cat "$T"/flood_*.log
sleep 1
kill -0 "$PID_controller" 2>/dev/null || note "(the run ended during the flood; RSS taken of memory and plant only)"
status=0
printf '%-11s %12s %12s %12s\n' service "RSS before" "RSS after" "peak (HWM)"
for s in memory plant controller; do
  p=PID_$s
  kill -0 "${!p}" 2>/dev/null || continue
  read -r r1 h1 < <(rss "${!p}")
  read -r r0 _ <<<"${before[$s]}"
  printf '%-11s %9.1f MB %9.1f MB %9.1f MB\n' $s "$(echo "$r0/1024" | bc -l)" "$(echo "$r1/1024" | bc -l)" "$(echo "$h1/1024" | bc -l)"
  [ "$r1" -lt $LIMIT_KB ] || { echo "FAIL: $s RSS $r1 kB >= 64 MB after the flood" >&2; status=1; }
done
[ $status = 0 ] || fail "RSS above the bound"
wait "$PID_controller" || fail "controller exit $? during the flood"
cmp "$T/sim.jsonl" "$T/ctl.jsonl" || fail "the run's JSON lines differ from fjm-sim under the flood"
kill -TERM "$PID_plant" "$PID_memory"
wait "$PID_plant" "$PID_memory" || true
"$FJM_BIN/history/fjm-history" --db "$T/h.db" iterations flood --json >"$T/hist.jsonl"
cmp "$T/sim.jsonl" "$T/hist.jsonl" || fail "the stored history differs from fjm-sim under the flood"
grep -h "ignored samples\|ignored plant states\|totals" "$T/plant.log" "$T/controller.log" "$T/memory.log" | sed 's/^/  /'
n=$(grep -h "ignored samples" "$T/plant.log" | grep -o "[0-9]* stale" | grep -o "[0-9]*")
[ "${n:-0}" -gt 0 ] || fail "the plant counted no stale junk command: did the flood reach it?"
echo "ok: $COUNT junk samples per service: every RSS < 64 MB, history equals fjm-sim"
