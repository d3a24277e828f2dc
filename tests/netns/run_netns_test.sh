#!/usr/bin/env bash
# fjm-plant, fjm-controller and fjm-memory on three "hosts": one network namespace each, joined
# by veth pairs to a bridge that lives in a fourth namespace, DDS over UDP between them.
#
#   (a) multicast   discovery by the default multicast group (profile "udp_only" of
#                   deploy/qos/fjm_fastdds_profiles.xml)
#   (b) peers       UDP multicast dropped in every namespace (nft or iptables); discovery through
#                   the initial peers of tests/netns/initial_peers.xml. Before it, a negative
#                   control: with multicast dropped, "udp_only" finds no peer.
#   (c) link cut    as (b), and the controller's link is down for 2 s in the middle of iteration
#                   1: the plant aborts the trial (command timeout), the controller restarts the
#                   iteration (plant timeout) once the link is back, the history is unaffected.
#   (d) discovery server (only when fast-discovery-server is installed: Debian's fastdds-tools)
#                   multicast dropped, the services are clients of a server in the memory's
#                   namespace (ROS_DISCOVERY_SERVER=<memory address>:11811, profile udp_only).
#
# Each run: the controller's JSON lines equal `fjm-sim --json` byte for byte, the memory's
# database holds the 3 iterations of short_m1_T1.yaml (integrity ok), and its learning
# trajectories and tracking traces equal those of run (a) (for (a) itself: 3 x 5001 samples).
#
# Needs root and `ip netns`; exit 77 (skipped) otherwise. Nothing is configured outside the
# namespaces it creates: the veth pairs are created directly inside them, and the addresses
# (10.231.X.0/24, X from the pid) exist only there. Everything it creates is removed on exit,
# also when it fails or is interrupted.
#
# Environment: FJM_BIN (services directory of the build), FJM_SRC (source tree), FJM_TEST_DOMAIN
# (DDS domain, default 42), FJM_NETNS_LOG_LEVEL (services' --log-level, default info),
# FJM_NETNS_CUT_DISCOVERY (discovery of the link-cut run: peers (default) or multicast),
# FJM_NETNS_CUT_SECONDS (how long the controller's link is down, default 2),
# FJM_NETNS_FILTER (nft, iptables or none: how multicast is counted / dropped; default the first
# of nft and iptables that is installed, else none),
# FJM_NETNS_KEEP=1 (keep the temporary directory with the logs also on success).
set -euo pipefail
: "${FJM_BIN:?FJM_BIN (the services directory of the build) must be set}"
: "${FJM_SRC:?FJM_SRC (the source tree) must be set}"

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "needs root (network namespaces)"
command -v ip >/dev/null 2>&1 || skip "no ip (iproute2)"
ip netns list >/dev/null 2>&1 || skip "ip netns is unavailable"
command -v sqlite3 >/dev/null 2>&1 || skip "no sqlite3"

DOMAIN=${FJM_TEST_DOMAIN:-42}
LOG_LEVEL=${FJM_NETNS_LOG_LEVEL:-info}
CUT_DISCOVERY=${FJM_NETNS_CUT_DISCOVERY:-peers}
CUT_SECONDS=${FJM_NETNS_CUT_SECONDS:-2}
SIM=$FJM_BIN/sim/fjm-sim
MEMORY=$FJM_BIN/memory/fjm-memory
PLANT=$FJM_BIN/plant/fjm-plant
CONTROLLER=$FJM_BIN/controller/fjm-controller
SHORT=$FJM_SRC/deploy/scenarios/short_m1_T1.yaml
PROFILES=$FJM_SRC/deploy/qos/fjm_fastdds_profiles.xml
PEERS_XML=$FJM_SRC/tests/netns/initial_peers.xml
for f in "$SIM" "$MEMORY" "$PLANT" "$CONTROLLER" "$SHORT" "$PROFILES" "$PEERS_XML"; do
  [ -e "$f" ] || { echo "FAIL: missing $f" >&2; exit 1; }
done
N_TICKS=5001  # ticks 0..5000 of short_m1_T1.yaml (T = 1 s, dt = 0.2 ms)
N_ITER=3

# Names and addresses unique to this run (a parallel run has another pid).
TAG=$$
X=$(($$ % 250 + 1))
NET=10.231.$X
NS_P=fjm-p-$TAG NS_C=fjm-c-$TAG NS_M=fjm-m-$TAG NS_B=fjm-b-$TAG
ADDR_P=$NET.1 ADDR_C=$NET.2 ADDR_M=$NET.3
ALL_NS="$NS_P $NS_C $NS_M $NS_B"
T=$(mktemp -d "${TMPDIR:-/tmp}/fjm-netns.XXXXXX")
CREATED_NS=()
T_START=$EPOCHREALTIME

source "$FJM_SRC/tests/common/shell.sh"  # fail, note, wait_log, sql
elapsed() { awk -v a="$1" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.2f", b - a }'; }
PHASE_T0=
TIMINGS=()
phase() {  # phase NAME: ends the current phase (if any), starts NAME
  if [ -n "$PHASE_T0" ]; then
    TIMINGS+=("$(printf '%-50s %7s s' "$PHASE_NAME" "$(elapsed "$PHASE_T0")")")
  fi
  PHASE_NAME=$1
  PHASE_T0=$EPOCHREALTIME
  [ "$1" = end ] || note "== $1"
}

cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  set +e
  [ "${PHASE_NAME:-end}" = end ] || phase end
  local t0=$EPOCHREALTIME
  for ns in "${CREATED_NS[@]}"; do
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null
  done
  wait 2>/dev/null
  for v in vp vc vm; do ip -n "$NS_B" link del "$v" 2>/dev/null; done
  for ns in "${CREATED_NS[@]}"; do ip netns del "$ns" 2>/dev/null; done
  local left
  left=$(ip netns list 2>/dev/null | awk -v t="-$TAG" '$1 ~ t"$"' | tr '\n' ' ')
  [ -z "$left" ] || echo "WARNING: namespaces left: $left"
  TIMINGS+=("$(printf '%-50s %7s s' "cleanup" "$(elapsed "$t0")")")
  echo "--- timings"
  printf '  %s\n' "${TIMINGS[@]}"
  printf '  %-50s %7s s\n' "total" "$(elapsed "$T_START")"
  if [ $rc -ne 0 ]; then
    echo "--- test failed (exit $rc); logs in $T:"
    for f in "$T"/*.log; do [ -f "$f" ] && { echo "== $f"; tail -25 "$f"; }; done
  elif [ "${FJM_NETNS_KEEP:-0}" = 1 ]; then
    echo "logs kept in $T"
  else
    rm -rf "$T"
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# --- the network ---------------------------------------------------------------------------------
# Bridge namespace NS_B: br0 with ports vp, vc, vm; each of them is one end of a veth pair whose
# other end is eth0 in NS_P, NS_C, NS_M. Multicast snooping off, so that the bridge floods
# multicast like a plain switch (no IGMP querier on this segment).
make_network() {
  local ns i=1 r
  for ns in $ALL_NS; do
    ip netns add "$ns"
    CREATED_NS+=("$ns")
    ip -n "$ns" link set lo up
  done
  ip -n "$NS_B" link add br0 type bridge
  ip -n "$NS_B" link set br0 type bridge mcast_snooping 0
  ip -n "$NS_B" link set br0 up
  for r in p c m; do
    ns=fjm-$r-$TAG
    ip link add "v$r" netns "$NS_B" type veth peer name eth0 netns "$ns"
    ip -n "$NS_B" link set "v$r" master br0 up
    ip -n "$ns" addr add "$NET.$i/24" dev eth0
    ip -n "$ns" link set eth0 up
    i=$((i + 1))
  done
}

# Multicast filter in the three service namespaces: FILTER=nft | iptables | none. With none (no
# packet filter installed) multicast is neither counted nor dropped and the negative control
# (b0) is skipped; (b) and (c) then only show that the initial-peers profile needs no multicast.
# (`ip link set eth0 multicast off` is no substitute: measured here, Fast DDS multicast discovery
# still worked with it on all three namespace interfaces.)
if [ -n "${FJM_NETNS_FILTER:-}" ]; then FILTER=$FJM_NETNS_FILTER
elif command -v nft >/dev/null 2>&1; then FILTER=nft
elif command -v iptables >/dev/null 2>&1; then FILTER=iptables
else FILTER=none
fi
case $FILTER in nft | iptables | none) ;; *) fail "FJM_NETNS_FILTER='$FILTER': nft, iptables or none" ;; esac
if [ "$FILTER" = none ]; then DROPPED="multicast NOT dropped (no nft/iptables)"; else DROPPED="multicast dropped"; fi

# mcast_rules NS count|drop: UDP to 224.0.0.0/4, in and out, counted or dropped.
mcast_rules() {
  local ns=$1 verdict=$2
  case $FILTER in
    nft)
      local v=""; [ "$verdict" = drop ] && v=drop
      ip netns exec "$ns" nft -f - <<EOF
table ip fjm
delete table ip fjm
table ip fjm {
  chain in  { type filter hook input priority 0; ip daddr 224.0.0.0/4 meta l4proto udp counter $v; }
  chain out { type filter hook output priority 0; ip daddr 224.0.0.0/4 meta l4proto udp counter $v; }
}
EOF
      ;;
    iptables)
      local v=(); [ "$verdict" = drop ] && v=(-j DROP)
      ip netns exec "$ns" iptables -F INPUT
      ip netns exec "$ns" iptables -F OUTPUT
      ip netns exec "$ns" iptables -A INPUT -p udp -d 224.0.0.0/4 "${v[@]}"
      ip netns exec "$ns" iptables -A OUTPUT -p udp -d 224.0.0.0/4 "${v[@]}"
      ;;
    none) ;;
  esac
}
# mcast_counts NS: "in/out" packets that matched the rules (since they were set).
mcast_counts() {
  local ns=$1
  case $FILTER in
    nft)
      ip netns exec "$ns" nft list table ip fjm |
        awk '/chain in/ {c="in"} /chain out/ {c="out"} /counter packets/ {for (i=1;i<=NF;i++) if ($i=="packets") n[c]=$(i+1)} END {printf "%d/%d", n["in"], n["out"]}'
      ;;
    iptables)
      local i o
      i=$(ip netns exec "$ns" iptables -L INPUT -vnx | awk 'NR>2 && $0 ~ /224.0.0.0\/4/ {s+=$1} END {print s+0}')
      o=$(ip netns exec "$ns" iptables -L OUTPUT -vnx | awk 'NR>2 && $0 ~ /224.0.0.0\/4/ {s+=$1} END {print s+0}')
      echo "$i/$o"
      ;;
    none) echo "n/a" ;;
  esac
}
mcast_report() {  # mcast_report LABEL: UDP multicast packets in/out per namespace
  echo "  $1: UDP multicast packets in/out: plant $(mcast_counts "$NS_P"), controller $(mcast_counts "$NS_C"), memory $(mcast_counts "$NS_M") ($FILTER)"
}

# --- the services --------------------------------------------------------------------------------
PIDS=()
# start NAME NS CMD...: CMD in namespace NS in the background, stdout in $T/NAME.out, stderr (the
# log) in $T/NAME.log, pid in PID_NAME (ip netns exec execs CMD: the pid is the service's).
start() {
  local name=$1 ns=$2; shift 2
  : >"$T/$name.out"; : >"$T/$name.log"  # emptied now, not later in the child (see services/lib.sh)
  ip netns exec "$ns" "$@" >>"$T/$name.out" 2>>"$T/$name.log" &
  PIDS+=($!)
  printf -v "PID_$name" '%s' $!
}
# stop NAME: SIGTERM, wait up to 10 s, then SIGKILL.
stop() {
  local pid_var=PID_$1 i=0
  local pid=${!pid_var}
  kill -TERM "$pid" 2>/dev/null || return 0
  while kill -0 "$pid" 2>/dev/null; do
    i=$((i + 1))
    if [ $i -gt 200 ]; then kill -9 "$pid" 2>/dev/null; break; fi
    sleep 0.05
  done
  wait "$pid" 2>/dev/null || true
}

# check_db RUN: the memory's database of run RUN (after the memory stopped).
LCOLS="iteration, tick, t, delta_hat, theta_1, theta_2, theta_3, theta_4, theta_5, theta_6, theta_7, theta_8, theta_9, theta_10, theta_11"
TCOLS="iteration, tick, t, y_d, x1, e1, e_r, eps1, s, lower, upper, u, u_sat"
check_db() {
  local run=$1 db=$T/$1.db ref=$T/multicast.db
  [ -f "$db" ] || fail "$run: no database $db"
  local integrity iters learn traces
  integrity=$(sql "$db" "PRAGMA integrity_check")
  [ "$integrity" = ok ] || fail "$run: integrity_check says '$integrity'"
  iters=$(sql "$db" "SELECT COUNT(*) || ' ' || MIN(iteration) || '..' || MAX(iteration) FROM iterations WHERE run_id = '$run'")
  [ "$iters" = "$N_ITER 0..$((N_ITER - 1))" ] || fail "$run: iterations in the database: '$iters', expected $N_ITER (0..$((N_ITER - 1)))"
  learn=$(sql "$db" "SELECT COUNT(*) FROM learning WHERE run_id = '$run'")
  [ "$learn" = $((N_ITER * N_TICKS)) ] || fail "$run: $learn learning samples, expected $((N_ITER * N_TICKS))"
  traces=$(sql "$db" "SELECT COUNT(*) FROM traces WHERE run_id = '$run'")
  [ "$traces" -gt 0 ] || fail "$run: no tracking traces stored"
  if [ "$db" != "$ref" ]; then
    local d
    d=$(sql "$db" "ATTACH '$ref' AS r;
      SELECT (SELECT COUNT(*) FROM (SELECT $LCOLS FROM learning WHERE run_id = '$run'
                                    EXCEPT SELECT $LCOLS FROM r.learning WHERE run_id = 'multicast'))
        || ' ' || (SELECT COUNT(*) FROM (SELECT $TCOLS FROM traces WHERE run_id = '$run'
                                    EXCEPT SELECT $TCOLS FROM r.traces WHERE run_id = 'multicast'))
        || ' ' || (SELECT COUNT(*) FROM r.traces WHERE run_id = 'multicast')")
    [ "$d" = "0 0 $traces" ] || fail "$run: stored history differs from run (a) (learning rows differing, trace rows differing, trace rows of (a): $d; this run: $traces trace rows)"
  fi
  echo "  $run: database ok: integrity ok, $N_ITER iterations, $learn learning samples, $traces trace rows$([ "$db" != "$ref" ] && echo ", all equal to run (a)")"
}

# run_services RUN PROFILE_ARGS...: memory and plant in their namespaces, then the controller
# (foreground unless CUT=1); checks the JSON lines and the database.
run_services() {
  local run=$1; shift
  local q=(--domain "$DOMAIN" --log-level "$LOG_LEVEL" "$@")
  local t0=$EPOCHREALTIME
  start "${run}_memory" "$NS_M" "$MEMORY" --db "$T/$run.db" "${q[@]}"
  start "${run}_plant" "$NS_P" "$PLANT" --scenario "$SHORT" --run-id "$run" "${q[@]}"
  start "${run}_controller" "$NS_C" "$CONTROLLER" --scenario "$SHORT" --run-id "$run" --json "${q[@]}"
  local cpid_var=PID_${run}_controller
  local cpid=${!cpid_var}
  local clog=$T/${run}_controller.log plog=$T/${run}_plant.log
  if [ "${CUT:-0}" = 1 ]; then
    wait_log "$plog" "iteration 1 started" 60
    # 0.2 s into the iteration, or a third of iteration 0's wall time when that was shorter.
    local delay
    delay=$(awk '/iteration 0 done: .* ticks in/ { w = $(NF - 1) } END { d = (w > 0 && w / 3 < 0.2) ? w / 3 : 0.2; printf "%.3f", d }' "$plog")
    sleep "$delay"
    grep -q "iteration 1 done" "$plog" && fail "$run: iteration 1 finished within $delay s: not a cut in the middle of an iteration"
    ip -n "$NS_C" link set eth0 down
    local cut_at=$EPOCHREALTIME
    note "$run: controller link (eth0 in $NS_C) down, $delay s after the plant's 'iteration 1 started'"
    sleep "$CUT_SECONDS"
    grep -q "iteration 1 done" "$plog" && fail "$run: the plant finished iteration 1 while the controller's link was down"
    ip -n "$NS_C" link set eth0 up
    note "$run: controller link up again after $(elapsed "$cut_at") s"
  fi
  local deadline=$((EPOCHSECONDS + 120))
  while kill -0 "$cpid" 2>/dev/null; do
    [ "$EPOCHSECONDS" -le "$deadline" ] || { kill -9 "$cpid"; fail "$run: the controller did not finish within 120 s"; }
    sleep 0.01
  done
  local rc=0
  wait "$cpid" || rc=$?
  local secs
  secs=$(elapsed "$t0")
  [ $rc = 0 ] || fail "$run: controller exit $rc"
  stop "${run}_plant"
  stop "${run}_memory"
  cp "$T/${run}_controller.out" "$T/$run.jsonl"
  cmp "$T/sim.jsonl" "$T/$run.jsonl" || fail "$run: the controller's JSON lines differ from fjm-sim --json"
  echo "  $run: controller done in $secs s (services started to controller exit); JSON lines ($(wc -l <"$T/$run.jsonl")) equal fjm-sim --json"
  grep -o "iteration [0-9] committed.*" "$clog" | sed "s/^/    /"
  check_db "$run"
}

# --- the test ------------------------------------------------------------------------------------
# Namespaces of an earlier run that was killed without its clean-up (SIGKILL, e.g. a ctest
# timeout): reported, not touched (remove them with `ip netns pids NS | xargs -r kill -9;
# ip netns del NS`).
stale=$(ip netns list 2>/dev/null | awk '$1 ~ /^fjm-[pcmb]-[0-9]+$/ {print $1}' |
  while read -r ns; do kill -0 "${ns##*-}" 2>/dev/null || echo "$ns"; done | tr '\n' ' ')
[ -z "$stale" ] || echo "WARNING: namespaces of an earlier run are left: $stale"
phase "network setup ($FILTER for multicast)"
make_network
echo "  namespaces $ALL_NS; plant $ADDR_P, controller $ADDR_C, memory $ADDR_M (bridge br0 in $NS_B); DDS domain $DOMAIN"
ip -n "$NS_P" route get "$ADDR_C" >/dev/null || fail "no route from the plant to the controller"
sed "s/10\\.231\\.0\\./$NET./g" "$PEERS_XML" >"$T/initial_peers.xml"
grep -c "<address>$NET\\." "$T/initial_peers.xml" | grep -qx 3 || fail "initial peers of $T/initial_peers.xml are not the 3 namespace addresses"

phase "fjm-sim reference"
"$SIM" "$SHORT" --json -q >"$T/sim.jsonl"
[ "$(wc -l <"$T/sim.jsonl")" = $N_ITER ] || fail "fjm-sim printed $(wc -l <"$T/sim.jsonl") JSON lines, expected $N_ITER"

phase "(a) multicast discovery (udp_only)"
for ns in "$NS_P" "$NS_C" "$NS_M"; do mcast_rules "$ns" count; done
run_services multicast --profile "$PROFILES" --profile-name udp_only
mcast_report multicast
if [ "$FILTER" != none ]; then
  for ns in "$NS_P" "$NS_C" "$NS_M"; do
    [ "$(mcast_counts "$ns" | cut -d/ -f1)" -gt 0 ] || fail "multicast: $ns received no UDP multicast: discovery was not by multicast"
  done
fi

if [ "$FILTER" != none ]; then
  # Negative control: udp_only with multicast dropped must not find the memory (exit 4 after
  # --memory-timeout). No plant runs: were the memory found, the controller would wait for one,
  # hence the timeout.
  phase "(b0) multicast dropped, udp_only: no discovery"
  for ns in "$NS_P" "$NS_C" "$NS_M"; do mcast_rules "$ns" drop; done
  q0=(--domain "$DOMAIN" --log-level "$LOG_LEVEL" --profile "$PROFILES" --profile-name udp_only)
  start control_memory "$NS_M" "$MEMORY" --db "$T/control.db" "${q0[@]}"
  rc=0
  timeout -s KILL 20 ip netns exec "$NS_C" "$CONTROLLER" --scenario "$SHORT" --run-id control \
    --memory-timeout 3000 "${q0[@]}" >"$T/control_controller.log" 2>&1 || rc=$?
  stop control_memory
  [ $rc != 0 ] || fail "with multicast dropped the controller still found the memory by multicast discovery: the drop does not work"
  grep -q "is new\|resumes at" "$T/control_controller.log" &&
    fail "with multicast dropped the controller still found the memory (exit $rc): the drop does not work"
  [ $rc = 4 ] || fail "control: the controller failed with exit $rc, expected 4 (no learning memory)"
  echo "  control: controller exit $rc: $(grep -o 'no learning memory.*' "$T/control_controller.log" | head -1)"
  mcast_report control
  [ "$(mcast_counts "$NS_C" | cut -d/ -f2)" -gt 0 ] || fail "control: the controller sent no multicast (nothing was dropped)"
else
  echo "WARNING: neither nft nor iptables: multicast is not dropped in (b), (c), (d); negative control skipped"
fi

phase "(b) initial peers, $DROPPED"
for ns in "$NS_P" "$NS_C" "$NS_M"; do mcast_rules "$ns" drop; done  # counters from 0
run_services peers --profile "$T/initial_peers.xml" --profile-name fjm_initial_peers
mcast_report peers

case $CUT_DISCOVERY in
  peers)
    phase "(c) link cut ${CUT_SECONDS} s, initial peers, $DROPPED"
    for ns in "$NS_P" "$NS_C" "$NS_M"; do mcast_rules "$ns" drop; done
    CUT=1 run_services linkcut --profile "$T/initial_peers.xml" --profile-name fjm_initial_peers
    ;;
  multicast)
    phase "(c) link cut ${CUT_SECONDS} s, multicast discovery"
    for ns in "$NS_P" "$NS_C" "$NS_M"; do mcast_rules "$ns" count; done
    CUT=1 run_services linkcut --profile "$PROFILES" --profile-name udp_only
    ;;
  *) fail "FJM_NETNS_CUT_DISCOVERY='$CUT_DISCOVERY': peers or multicast" ;;
esac
mcast_report linkcut
plog=$T/linkcut_plant.log clog=$T/linkcut_controller.log
aborted=$(grep -o "no command for tick [0-9]* of iteration 1 within 500 ms: trial aborted" "$plog" | head -1)
[ -n "$aborted" ] || fail "linkcut: the plant did not log 'no command for tick ... of iteration 1 within 500 ms: trial aborted'"
restarted=$(grep -o "no plant state for [0-9]* ms at tick [0-9]* of iteration 1: aborting the trial and starting iteration 1 again" "$clog" | head -1)
[ -n "$restarted" ] || fail "linkcut: the controller did not log 'no plant state for ... ms ... starting iteration 1 again'"
starts=$(grep -c "iteration 1 started" "$plog")
[ "$starts" -ge 2 ] || fail "linkcut: iteration 1 started $starts time(s) on the plant, expected a retry"
grep -q "0 restarted trials" "$clog" && fail "linkcut: the controller counts no restarted trial"
echo "  linkcut: plant: $aborted"
echo "  linkcut: controller: $restarted"
echo "  linkcut: iteration 1 started $starts times on the plant; controller: $(grep -o '[0-9]* restarted trials' "$clog")"
grep -h "iteration 1 \(started\|done\)\|no command for tick\|lost liveliness\|no plant state" "$plog" "$clog" |
  sort | sed 's/^/    /'

# (d), optional: a Fast DDS discovery server (fast-discovery-server of Debian's fastdds-tools) in
# the memory's namespace; the services are its clients through ROS_DISCOVERY_SERVER, with the
# udp_only profile and multicast still dropped.
DS=$(command -v fast-discovery-server || true)
if [ -n "$DS" ]; then
  phase "(d) discovery server, $DROPPED"
  for ns in "$NS_P" "$NS_C" "$NS_M"; do mcast_rules "$ns" drop; done
  start discovery_server "$NS_M" "$DS" -i 0 -l "$ADDR_M" -p 11811
  wait_log "$T/discovery_server.out" "Server is running" 10
  ROS_DISCOVERY_SERVER=$ADDR_M:11811 run_services dserver --profile "$PROFILES" --profile-name udp_only
  stop discovery_server
  mcast_report dserver
  RUN_D="; (d) discovery server"
else
  echo "  (d) discovery server: skipped (no fast-discovery-server; Debian package fastdds-tools)"
  RUN_D=
fi

phase end
echo "ok: (a) multicast, (b) initial peers ($DROPPED), (c) link cut of $CUT_SECONDS s ($CUT_DISCOVERY)$RUN_D: JSON lines equal fjm-sim, 3 iterations stored each"
