#!/usr/bin/env bash
# Mixed vendors on one domain: the plant on one DDS vendor, the controller on the other, the
# memory on either (--dds: Fast DDS and Cyclone DDS speak RTPS to each other with the same
# topics, types and QoS). Two runs, each with a memory of its own: plant Cyclone + controller
# Fast DDS + memory Cyclone, then plant Fast DDS + controller Cyclone + memory Fast DDS. Both
# controllers' JSON lines are byte-identical to fjm-sim --json and each memory holds every sample.
source "$(dirname "$0")/lib.sh"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
run() {  # run NAME PLANT_VENDOR CONTROLLER_VENDOR MEMORY_VENDOR
  local name=$1
  start "memory_$name" "$MEMORY" --db "$T/$name.db" --dds "$4"
  start "plant_$name" "$PLANT" --scenario "$SHORT" --run-id "$name" --dds "$2"
  "$CONTROLLER" --scenario "$SHORT" --run-id "$name" --json --dds "$3" >"$T/$name.jsonl" \
    2>"$T/controller_$name.log" || fail "controller ($name) exit $?"
  grep -q "Cyclone DDS" "$T/plant_$name.log" "$T/controller_$name.log" \
    || fail "$name: no service says it runs on Cyclone DDS"
  cmp "$T/sim.jsonl" "$T/$name.jsonl" || { diff "$T/sim.jsonl" "$T/$name.jsonl" | head; fail "$name: JSON lines differ"; }
  local n
  n=$(sql "$T/$name.db" "SELECT COUNT(*) FROM learning WHERE run_id = '$name'")
  [ "$n" -eq $((3 * 5001)) ] || fail "$name: learning rows: $n"
  kill -TERM "$(eval echo "\$PID_plant_$name")" "$(eval echo "\$PID_memory_$name")"
  echo "ok: $name (plant $2, controller $3, memory $4): JSON lines == fjm-sim --json, $n learning rows"
}
run cyc_fast_cyc cyclonedds fastdds cyclonedds
run fast_cyc_fast fastdds cyclonedds fastdds
