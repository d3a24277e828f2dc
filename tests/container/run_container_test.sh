#!/usr/bin/env bash
# Container test of fjm-ailc: builds the image of docker/Dockerfile with podman (no registry),
# starts memory, plant and controller as three containers on their own podman network (DDS over
# UDP, profile udp_only), runs 2 iterations of deploy/scenarios/short_m1_T1.yaml and checks
#   - the SQLite history on the memory's volume: 2 iterations committed, 2 * (n + 1) learning
#     rows, PRAGMA integrity_check = ok;
#   - the controller's JSON lines equal `fjm-sim --json --iterations 2` run in the same image.
# Containers, network and volume are removed at the end, also when the test fails.
#
#   bash tests/container/run_container_test.sh [--no-cache] [--keep] [--build-only]
#
# Needs root, podman, runc, debootstrap (apt-get install -y --no-install-recommends podman
# buildah runc debootstrap). Exit 77 (ctest: skipped) when they are missing.
# Environment:
#   FJM_CACHE        cache directory of the Debian minbase tarball (default /var/cache/fjm-ailc)
#   FJM_MIRROR       Debian mirror for debootstrap (default: the host's apt mirror)
#   FJM_IMAGE        image name (default localhost/fjm-ailc:test)
#   FJM_JOBS         compile jobs inside the build (default 2)
#   FJM_CTR_DOMAIN   DDS domain id inside the containers (default 7)
#   FJM_CTR_SUBNET   subnet of the test network (default 10.89.77.0/24)
#   FJM_CTR_TIMEOUT  seconds the controller may take (default 600)
set -euo pipefail

top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
no_cache=() keep=0 build_only=0
for a in "$@"; do
  case $a in
    --no-cache) no_cache=(--no-cache) ;;
    --keep) keep=1 ;;
    --build-only) build_only=1 ;;
    -h | --help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "unknown argument $a" >&2; exit 2 ;;
  esac
done

skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root (debootstrap, rootful podman)"
for t in podman runc debootstrap tar; do
  command -v "$t" >/dev/null || skip "$t not installed (apt-get install -y --no-install-recommends podman buildah runc debootstrap)"
done

cache=${FJM_CACHE:-/var/cache/fjm-ailc}
image=${FJM_IMAGE:-localhost/fjm-ailc:test}
jobs=${FJM_JOBS:-2}
domain=${FJM_CTR_DOMAIN:-7}
subnet=${FJM_CTR_SUBNET:-10.89.77.0/24}
ctl_timeout=${FJM_CTR_TIMEOUT:-600}
scenario_src=$top/deploy/scenarios/short_m1_T1.yaml
scenario=/opt/fjm-ailc/share/fjm-ailc/scenarios/short_m1_T1.yaml
iterations=2
run_id=ctr-test
tarball=$cache/debian-bookworm-minbase.tar
base_bookworm=docker.io/library/debian:bookworm
base_slim=docker.io/library/debian:bookworm-slim

host_mirror() {
  # The first http(s) URI of the host's main Debian archive (deb822 or one-line format).
  local m
  m=$(grep -hsE '^URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | awk '{print $2}' |
    grep -v security | head -n1 || true)
  [ -n "$m" ] || m=$(grep -hsE '^deb ' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null |
    awk '{print $2}' | grep -E 'debian/?$' | grep -v security | head -n1 || true)
  echo "${m:-http://deb.debian.org/debian}"
}
mirror=${FJM_MIRROR:-$(host_mirror)}

work=$(mktemp -d /tmp/fjm-ctr.XXXXXX)
tag=fjmct$$
net=$tag-net
vol=$tag-data
containers=("$tag-memory" "$tag-plant" "$tag-controller")
declare -A measured=()

# podman with runc and explicit ulimits (the defaults of this machine's podman do not work here).
cat >"$work/containers.conf" <<'EOF'
[containers]
default_ulimits = ["nofile=1024:1024", "nproc=1024:1024"]

[engine]
runtime = "runc"
EOF
export CONTAINERS_CONF=$work/containers.conf

unmount_under() {
  local d=$1
  [ -d "$d" ] || return 0
  local m
  for m in $(findmnt -rn -o TARGET | grep -F "$d/" | sort -r || true); do umount -l "$m" || true; done
  return 0
}

cleanup() {
  local rc=$?
  set +e
  for c in "${containers[@]}"; do podman rm -f -v -t 5 "$c" >/dev/null 2>&1; done
  podman network rm -f "$net" >/dev/null 2>&1
  podman volume rm -f "$vol" >/dev/null 2>&1
  unmount_under "$work/rootfs"
  if [ "$keep" = 1 ] || { [ $rc -ne 0 ] && [ $rc -ne 77 ]; }; then
    echo "logs kept in $work"
  else
    rm -rf --one-file-system "$work"
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# --- 1. Debian 12 minbase, debootstrap'd once, cached as a tarball ----------------------------
mkdir -p "$cache"
exec 9>"$cache/.lock"
flock 9
if [ ! -s "$tarball" ]; then
  echo "== debootstrap --variant=minbase bookworm from $mirror (first run, cached in $tarball)"
  t0=$(now)
  rootfs=$work/rootfs
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    { tail -n 20 "$work/debootstrap.log"; fail "debootstrap failed (log $work/debootstrap.log)"; }
  # The apt sources of the official image (bookworm, bookworm-updates, bookworm-security), on
  # the host's mirror, so that the image's packages are those of an up-to-date Debian 12.
  security=${mirror%/debian}/debian-security
  [ "$security" != "$mirror/debian-security" ] || security=http://deb.debian.org/debian-security
  rm -f "$rootfs/etc/apt/sources.list"
  cat >"$rootfs/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: $mirror
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: $security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  # As the official images: no downloaded package files, no lists, no recommends.
  printf 'APT::Install-Recommends "false";\nAPT::Install-Suggests "false";\n' \
    >"$rootfs/etc/apt/apt.conf.d/99fjm-no-recommends"
  chroot "$rootfs" apt-get clean
  rm -rf "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/log/*.log "$rootfs"/var/cache/apt/*.bin
  unmount_under "$rootfs"
  tar --numeric-owner -C "$rootfs" -cf "$tarball.tmp" . && mv "$tarball.tmp" "$tarball"
  unmount_under "$rootfs"
  rm -rf --one-file-system "$rootfs"
  measured[debootstrap]="$(since "$t0") s"
  echo "   done in ${measured[debootstrap]} ($(du -h "$tarball" | cut -f1))"
else
  measured[debootstrap]="cached ($tarball)"
fi
# Imported only when missing (the same tarball gives the same image id; a new debootstrap a new
# one, and then every cached layer is rebuilt).
for name in "$base_bookworm" "$base_slim"; do
  if ! podman image exists "$name"; then
    if [ "$name" = "$base_bookworm" ]; then
      echo "== podman import $tarball as $name"
      t0=$(now)
      podman import -q --change 'CMD ["bash"]' "$tarball" "$name" >/dev/null
      measured[import]="$(since "$t0") s"
    else
      podman tag "$base_bookworm" "$name"  # the same minbase serves as the slim variant
    fi
  fi
done
flock -u 9

# --- 2. the image -----------------------------------------------------------------------------
echo "== podman build -f docker/Dockerfile -t $image ${no_cache[*]} (log $work/build.log)"
t0=$(now)
podman build --pull=never --network host "${no_cache[@]}" --build-arg FJM_JOBS="$jobs" \
  -f "$top/docker/Dockerfile" -t "$image" "$top" >"$work/build.log" 2>&1 ||
  { tail -n 30 "$work/build.log"; fail "podman build failed (log $work/build.log)"; }
measured[build]="$(since "$t0") s"
size=$(podman image inspect --format '{{.Size}}' "$image")
measured[image]="$(awk -v s="$size" 'BEGIN { printf "%.1f MB", s / 1e6 }') ($size bytes)"
echo "   built in ${measured[build]}, image ${measured[image]}"
podman run --rm "$image" --help >"$work/help.txt" || fail "entrypoint --help failed"
for s in plant controller memory sim; do
  grep -E "^  $s " "$work/help.txt" | grep -q 'not in this image' && fail "fjm-$s is not in the image"
done
if [ "$build_only" = 1 ]; then
  for k in debootstrap import build image; do [ -z "${measured[$k]:-}" ] || printf '  %-12s %s\n' "$k" "${measured[$k]}"; done
  exit 0
fi

# --- 3. the distributed run: memory, plant, controller on one podman network -------------------
podman network create --internal --subnet "$subnet" "$net" >/dev/null
podman volume create "$vol" >/dev/null
dds=(--domain "$domain" --profile-name udp_only)
echo "== run: network $net ($subnet, internal), volume $vol, domain $domain, scenario $(basename "$scenario_src"), $iterations iterations"
t0=$(now)
podman run -d --name "$tag-memory" --network "$net" -v "$vol:/data" "$image" \
  memory --db /data/fjm-memory.db "${dds[@]}" >/dev/null
podman run -d --name "$tag-plant" --network "$net" "$image" \
  plant --scenario "$scenario" --run-id "$run_id" "${dds[@]}" >/dev/null
rc=0
timeout "$ctl_timeout" podman run --name "$tag-controller" --network "$net" "$image" \
  controller --scenario "$scenario" --run-id "$run_id" --iterations "$iterations" --json "${dds[@]}" \
  >"$work/controller.jsonl" 2>"$work/controller.log" || rc=$?
measured[run]="$(since "$t0") s"
podman stop -t 10 "$tag-memory" "$tag-plant" >/dev/null 2>&1 || true
podman logs "$tag-memory" >"$work/memory.log" 2>&1 || true
podman logs "$tag-plant" >"$work/plant.log" 2>&1 || true
if [ $rc -ne 0 ]; then
  for f in controller memory plant; do echo "--- $f.log (tail)"; tail -n 15 "$work/$f.log"; done
  fail "fjm-controller exited with $rc"
fi

# --- 4. checks ----------------------------------------------------------------------------------
podman run --rm "$image" sim --json --quiet --iterations "$iterations" "$scenario" \
  >"$work/sim.jsonl" 2>"$work/sim.log" || fail "fjm-sim failed"
n_json=$(grep -c . "$work/controller.jsonl" || true)
[ "$n_json" -eq "$iterations" ] || fail "controller printed $n_json JSON lines, expected $iterations"
cmp -s "$work/controller.jsonl" "$work/sim.jsonl" ||
  { diff "$work/sim.jsonl" "$work/controller.jsonl" | head -n 10; fail "controller JSON != fjm-sim JSON"; }
echo "   controller JSON lines == fjm-sim --json ($n_json lines)"

sql() { podman run --rm -v "$vol:/data" "$image" sqlite3 -batch -noheader /data/fjm-memory.db "$1"; }
n_ticks=$(sql "SELECT n_ticks FROM runs WHERE run_id = '$run_id';")
n_iter=$(sql "SELECT count(*) FROM iterations WHERE run_id = '$run_id';")
n_learn=$(sql "SELECT count(*) FROM learning WHERE run_id = '$run_id';")
integrity=$(sql "PRAGMA integrity_check;")
expect_learn=$((iterations * (n_ticks + 1)))
echo "   history: n_ticks $n_ticks, iterations $n_iter, learning rows $n_learn, integrity_check $integrity"
[ "$n_iter" -eq "$iterations" ] || fail "$n_iter iterations committed, expected $iterations"
[ "$n_learn" -eq "$expect_learn" ] || fail "$n_learn learning rows, expected $expect_learn"
[ "$n_learn" -eq $((iterations * 5001)) ] || fail "$n_learn learning rows, expected $((iterations * 5001))"
[ "$integrity" = ok ] || fail "integrity_check: $integrity"
echo "   iteration|J|max_abs_e1_after_Ts|violated|samples"
sql "SELECT iteration, J, max_abs_e1_after_Ts, violated, samples FROM iterations WHERE run_id = '$run_id' ORDER BY iteration;" |
  sed 's/^/   /'

echo "== PASS"
for k in debootstrap import build image run; do
  [ -z "${measured[$k]:-}" ] || printf '  %-12s %s\n' "$k" "${measured[$k]}"
done
