#!/usr/bin/env bash
# The main job: the paper demo, distributed. Installs what it needs, builds, then starts the
# learning memory, the plant and the controller as three processes on this host (DDS over
# loopback / shared memory), runs the paper's M1 scenario (7 iterations of 6 s at dt = 0.2 ms),
# prints the per-iteration table and leaves the SQLite history for inspection.
#
#   bash deploy/demo.sh [--secure] [SCENARIO.yaml] [extra fjm-controller flags]
# --secure: DDS-Security (deploy/docs/security.md): makes the PKI once with
# deploy/security/make-pki.sh into $FJM_PKI (default ./fjm-pki; kept on later runs) and runs
# each service with its own identity.
# Environment: FJM_DB (default ./fjm-demo.db), FJM_DOMAIN (default 42), FJM_RUN_ID (default
# paper-m1), FJM_SKIP_BUILD=1 to use an existing build.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
secure=0
if [ "${1:-}" = --secure ]; then secure=1; shift; fi
scenario=${1:-$top/deploy/scenarios/paper_m1_kc0.07.yaml}
shift || true
if [ "${FJM_SKIP_BUILD:-0}" != 1 ]; then
  bash "$top/deploy/install-deps.sh"
  bash "$top/deploy/build.sh" >/dev/null
fi
bin=${FJM_BUILD_DIR:-$top/build}/services
db=${FJM_DB:-$PWD/fjm-demo.db}
export FJM_DOMAIN=${FJM_DOMAIN:-42}
run_id=${FJM_RUN_ID:-paper-m1}
if [ $secure = 1 ]; then
  pki=${FJM_PKI:-$PWD/fjm-pki}
  bash "$top/deploy/security/make-pki.sh" "$pki" >/dev/null
  export FJM_SECURITY=$pki
fi
logs=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT

echo "fjm-ailc demo: scenario $scenario, run '$run_id', domain $FJM_DOMAIN, history $db"
[ $secure = 0 ] || echo "  DDS-Security: identities in $FJM_SECURITY (plant, controller, memory each its own)"
echo "  service logs: $logs"
"$bin/memory/fjm-memory" --db "$db" >"$logs/memory.log" 2>&1 &
pids+=($!)
"$bin/plant/fjm-plant" --scenario "$scenario" --run-id "$run_id" >"$logs/plant.log" 2>&1 &
pids+=($!)
# --new-run: a second demo in the same file starts afresh (the earlier history is archived).
rc=0
"$bin/controller/fjm-controller" --scenario "$scenario" --run-id "$run_id" --new-run "$@" \
  2>"$logs/controller.log" || rc=$?
[ $rc -eq 0 ] || { echo "fjm-controller failed (exit $rc):"; tail -5 "$logs/controller.log"; }
echo
echo "history: $db   (try: sqlite3 $db 'SELECT iteration, J, delta_T FROM iterations WHERE run_id = \"$run_id\"')"
exit $rc
