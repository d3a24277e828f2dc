#!/usr/bin/env bash
# Resume after SIGKILL under DDS-Security: tests/services/resume_after_kill.sh with every service
# secured (FJM_SECURITY, each its own identity): the controller killed in iteration 1 resumes and
# the JSON lines and stored trajectories equal fjm-sim's and an uninterrupted secured run's.
# (The secured run's identity with fjm-sim under attack is security.attacks.)
set -euo pipefail
T0=$(mktemp -d "${TMPDIR:-/tmp}/fjm-pki.XXXXXX")
trap 'rm -rf "$T0"' EXIT
bash "$FJM_SRC/deploy/security/make-pki.sh" "$T0/pki" >/dev/null
export FJM_SECURITY=$T0/pki
# the services read FJM_SECURITY: a plant started this way runs secured
FJM_DOMAIN=$FJM_TEST_DOMAIN timeout 2 "$FJM_BIN/plant/fjm-plant" \
  --scenario "$FJM_SRC/deploy/scenarios/short_m1_T1.yaml" >"$T0/plant.log" 2>&1 || true
grep -q "DDS-Security on: identity CN=fjm-plant" "$T0/plant.log" ||
  { cat "$T0/plant.log"; echo "FAIL: FJM_SECURITY did not secure the plant"; exit 1; }
bash "$FJM_SRC/tests/services/resume_after_kill.sh"
