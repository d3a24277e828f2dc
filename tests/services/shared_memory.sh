#!/usr/bin/env bash
# Cyclone DDS with shared memory (deploy/cyclonedds_shm.xml: the per-tick pair over iceoryx): the
# lockstep identity (lockstep_identity.sh: the distributed JSON equals fjm-sim's, the store holds
# every iteration) with every service on Cyclone and shared memory on, or with
# FJM_SHM_TEST=resume_after_kill the resume after a SIGKILL of the controller, then a check that
# the per-tick pair really went over shared memory: far fewer UDP datagrams than ticks.
# iceoryx's names are fixed per host (/dev/shm/iceoryx_mgmt, /tmp/roudi), so the test runs in a
# private mount and network namespace of its own, with its own /dev/shm, /tmp, loopback and RouDi
# (parallel-safe; needs root and iox-roudi, Debian package iceoryx: skipped, exit 77, without).
set -euo pipefail
if [ "${FJM_SHM_INNER:-}" != 1 ]; then
  if [ "$(id -u)" != 0 ] || ! command -v unshare >/dev/null; then
    echo "skipped: needs root (unshare --mount --net)"; exit 77
  fi
  command -v iox-roudi >/dev/null || { echo "skipped: no iox-roudi (apt-get install iceoryx)"; exit 77; }
  # A container without CAP_SYS_ADMIN cannot make namespaces or mount: skipped too.
  unshare --mount --net --propagation private sh -c 'mount -t tmpfs fjm-probe /mnt' 2>/dev/null \
    || { echo "skipped: cannot create a mount + network namespace here"; exit 77; }
  exec unshare --mount --net --propagation private env FJM_SHM_INNER=1 bash "$0" "$@"
fi
mount -t tmpfs -o size=512m fjm-shm /dev/shm
# A fresh /tmp too (iceoryx's sockets have fixed names there). The source and build trees stay
# visible when they live under /tmp (a clone in /tmp, as a CI may make): they are bound back
# from the old /tmp, kept first at a mount point in the namespace's own /dev/shm.
old_tmp=/dev/shm/fjm-old-tmp
mkdir -p "$old_tmp"
mount --bind /tmp "$old_tmp"
# Each tree at its real place and at the path the tests use, if that is a symlink (resolved while
# the old /tmp is there: a symlinked path would point into the new, empty /tmp).
src_real=$(realpath -m "$FJM_SRC") bin_real=$(realpath -m "$FJM_BIN")
mount -t tmpfs -o size=512m fjm-tmp /tmp
for pair in "$src_real|$src_real" "$FJM_SRC|$src_real" "$bin_real|$bin_real" "$FJM_BIN|$bin_real"; do
  path=${pair%%|*} real=${pair#*|}
  case $path in /tmp/*) ;; *) continue ;; esac
  mountpoint -q "$path" && continue
  case $real in
    /tmp/*) real=$old_tmp/${real#/tmp/} ;;
  esac
  mkdir -p "$path"
  mount --bind "$real" "$path"
done
ip link set lo up
iox-roudi >/tmp/roudi.log 2>&1 &
roudi=$!
trap 'kill -TERM $roudi 2>/dev/null; sleep 0.3; kill -9 $roudi 2>/dev/null || true' EXIT
for _ in $(seq 200); do grep -q "RouDi is ready" /tmp/roudi.log && break; sleep 0.05; done
grep -q "RouDi is ready" /tmp/roudi.log || { cat /tmp/roudi.log; echo "FAIL: RouDi did not start"; exit 1; }
export FJM_DDS=cyclonedds CYCLONEDDS_URI=file://$FJM_SRC/deploy/cyclonedds_shm.xml
export FJM_TEST_KILL_DELAY=${FJM_TEST_KILL_DELAY:-0.02}
udp_out() { awk '/^Udp:/ { n++; if (n == 2) print $5 }' /proc/net/snmp; }
before=$(udp_out)
# FJM_SHM_TEST: lockstep_identity (the default: distributed JSON == fjm-sim's, 3 iterations) or
# resume_after_kill (a SIGKILL of the controller mid-iteration: it hangs now and then, see deploy/docs/limitations.md).
test=${FJM_SHM_TEST:-lockstep_identity}
bash "$(dirname "$0")/$test.sh"
sent=$(( $(udp_out) - before ))
# Over UDP the per-tick pair alone is 2 datagrams a tick. lockstep_identity steps 3 iterations of
# 5001 ticks; resume_after_kill at least 6 (the reference run's 3, the killed run's 1, part of 1, 2).
ticks=15003
[ "$test" = resume_after_kill ] && ticks=30006
echo "UDP datagrams sent in the namespace: $sent for at least $ticks ticks"
[ "$sent" -lt $((ticks / 4)) ] || { echo "FAIL: the per-tick pair went over UDP ($sent datagrams)"; exit 1; }
echo "ok: $test over shared memory; $sent UDP datagrams for >= $ticks ticks"
