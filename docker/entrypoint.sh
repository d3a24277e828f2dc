#!/bin/sh
# Entry point of the fjm-ailc image: the first argument selects the service.
#   plant|controller|memory|monitor|sim|sweep|history [ARGS...]   -> exec fjm-<name> ARGS...
#   pki OUTDIR [make-pki.sh options]                         -> the DDS-Security PKI (make-pki.sh)
#   --help | -h | help                                       -> this list
#   any other executable (sqlite3, sh, fjm-..., ...)          -> exec'd as given
set -eu

prefix=${FJM_PREFIX:-/opt/fjm-ailc}
services="plant controller memory monitor sim sweep history"

usage() {
  cat <<EOF
fjm-ailc container image: one image, every service. Usage:
  <image> SERVICE [ARGS...]      run fjm-SERVICE ARGS... (SERVICE --help: its options)
  <image> COMMAND [ARGS...]      run any other command of the image (e.g. sqlite3 /data/fjm-memory.db)
Services:
EOF
  for s in $services; do
    case $s in
      plant) d="the simulated manipulator (lockstep with the controller)" ;;
      controller) d="the learning controller (--scenario FILE, --json, --iterations N)" ;;
      memory) d="the learning memory, SQLite history (--db /data/fjm-memory.db)" ;;
      monitor) d="tracking-error monitor (Cyclone DDS)" ;;
      sim) d="in-process simulator (fjm-sim SCENARIO --json)" ;;
      sweep) d="grid / Monte Carlo study over scenario keys, in process (fjm-sweep BASE --vary plant.M=1.8:2.2:9)" ;;
      history) d="lists runs/iterations of a history file, exports CSV" ;;
    esac
    if [ -x "$prefix/bin/fjm-$s" ]; then mark=""; else mark="  [not in this image]"; fi
    printf '  %-11s %s%s\n' "$s" "$d" "$mark"
  done
  cat <<EOF
Scenarios: $prefix/share/fjm-ailc/scenarios/
QoS profiles: ${FJM_QOS_PROFILE:-$prefix/share/fjm-ailc/qos/fjm_fastdds_profiles.xml}
  (between containers use UDP: --profile-name udp_only or --udp-only)
  pki OUTDIR [--days N] [--rotate] [--viewer NAME]   make the DDS-Security files (make-pki.sh)
Environment: FJM_DOMAIN (DDS domain id), FJM_QOS_PROFILE (profiles file),
  FJM_SECURITY (DDS-Security identity directory; 'none': off)
EOF
}

if [ $# -eq 0 ]; then
  usage
  exit 0
fi
cmd=$1
shift
case $cmd in
  -h | --help | help)
    usage
    exit 0
    ;;
  pki)
    exec bash "$prefix/share/fjm-ailc/security/make-pki.sh" "$@"
    ;;
  plant | controller | memory | monitor | sim | sweep | history)
    bin=$prefix/bin/fjm-$cmd
    if [ ! -x "$bin" ]; then
      echo "fjm-entrypoint: service '$cmd' ($bin) is not in this image" >&2
      exit 127
    fi
    exec "$bin" "$@"
    ;;
  *)
    if command -v "$cmd" >/dev/null 2>&1; then
      exec "$cmd" "$@"
    fi
    echo "fjm-entrypoint: unknown service or command '$cmd'" >&2
    usage >&2
    exit 2
    ;;
esac
