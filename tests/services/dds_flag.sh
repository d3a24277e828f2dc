#!/usr/bin/env bash
# --dds / $FJM_DDS: the default is Fast DDS; cyclonedds selects Cyclone DDS (flag or variable, the
# flag wins); an unknown vendor, a missing Cyclone configuration file and --security with
# cyclonedds (not supported) are usage errors (exit 2) with one clear line.
source "$(dirname "$0")/lib.sh"
unset FJM_DDS
expect_exit() {  # expect_exit CODE PATTERN CMD...: CMD exits CODE and its stderr matches PATTERN
  local code=$1 pat=$2 rc=0; shift 2
  "$@" >"$T/out.log" 2>&1 || rc=$?
  [ "$rc" -eq "$code" ] || { cat "$T/out.log"; fail "exit $rc, expected $code: $*"; }
  grep -q -- "$pat" "$T/out.log" || { cat "$T/out.log"; fail "no '$pat' from: $*"; }
}
expect_exit 2 "dds" "$PLANT" --scenario "$SHORT" --dds nope
expect_exit 2 "security with --dds cyclonedds is not supported" \
  "$PLANT" --scenario "$SHORT" --dds cyclonedds --security "$T/no-pki"
expect_exit 2 "security with --dds cyclonedds is not supported" \
  env FJM_DDS=cyclonedds "$CONTROLLER" --scenario "$SHORT" --security "$T/no-pki"
expect_exit 2 "Cyclone DDS configuration file not found" \
  "$MEMORY" --db "$T/h.db" --dds cyclonedds --profile "$T/missing.xml"
# The vendor each way of choosing gives (the first log line names it).
vendor_of() {  # vendor_of CMD...: runs CMD until the plant is ready, prints fastdds or cyclonedds
  start probe "$@"
  wait_log "$T/probe.log" "plant ready" 10
  kill -TERM "$PID_probe"; wait "$PID_probe" 2>/dev/null || true
  if grep -q "Cyclone DDS" "$T/probe.log"; then echo cyclonedds; else echo fastdds; fi
}
[ "$(vendor_of "$PLANT" --scenario "$SHORT")" = fastdds ] || fail "the default is not Fast DDS"
[ "$(vendor_of env FJM_DDS=cyclonedds "$PLANT" --scenario "$SHORT")" = cyclonedds ] || fail "FJM_DDS=cyclonedds ignored"
[ "$(vendor_of "$PLANT" --scenario "$SHORT" --dds cyclonedds)" = cyclonedds ] || fail "--dds cyclonedds ignored"
[ "$(vendor_of env FJM_DDS=cyclonedds "$PLANT" --scenario "$SHORT" --dds fastdds)" = fastdds ] || fail "--dds does not override FJM_DDS"
echo "ok: --dds / FJM_DDS select the vendor (default Fast DDS); bad vendor, missing Cyclone file, cyclonedds + security: exit 2"
