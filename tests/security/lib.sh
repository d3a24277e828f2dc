# Shell library of the security tests (sourced after tests/services/lib.sh): the PKIs and the probe.
: "${FJM_PROBE:?FJM_PROBE (the fjm-probe executable) must be set}"
PKI_SH=$FJM_SRC/deploy/security/make-pki.sh
# make_pki DIR [make-pki.sh options]: a PKI, quietly
make_pki() { bash "$PKI_SH" "$@" >"$T/make-pki.log" 2>&1 || { cat "$T/make-pki.log"; fail "make-pki.sh $*"; }; }
# probe NAME ARGS...: fjm-probe in the background (stdout in $T/NAME.out), pid in PID_NAME
probe() {
  local name=$1; shift
  : >"$T/$name.out"; : >"$T/$name.log"  # emptied now, not later in the child (see services/lib.sh)
  "$FJM_PROBE" --domain "$FJM_DOMAIN" "$@" >>"$T/$name.out" 2>>"$T/$name.log" &
  PIDS+=($!)
  printf -v "PID_$name" '%s' $!
}
# value NAME KEY TOPIC: the number on the line "KEY TOPIC N" of probe NAME's output (-1: none)
value() {
  local v
  v=$(awk -v k="$2" -v t="$3" '$1 == k && $2 == t { print $3 }' "$T/$1.out" | tail -1)
  echo "${v:--1}"
}
expect_line() { grep -qx -- "$2" "$T/$1.out" || { cat "$T/$1.out"; fail "$1: no line '$2'"; }; }
# history_sha DB: sha256 of everything the memory stored (schema and rows)
history_sha() { sqlite3 "$1" .dump | sha256sum | cut -d' ' -f1; }
# wait_probe NAME [SECS]: waits for probe NAME to exit (default 60 s after it was told to stop);
# a probe still running then is a hang: its threads' stacks (gdb, if installed) go to the log
wait_probe() {
  local name=$1 secs=${2:-60} pid i=0
  pid=$(eval echo "\$PID_$name")
  while kill -0 "$pid" 2>/dev/null && [ $i -lt $((secs * 10)) ]; do sleep 0.1; i=$((i + 1)); done
  if kill -0 "$pid" 2>/dev/null; then
    if command -v gdb >/dev/null; then
      timeout 60 gdb -p "$pid" -batch -ex "thread apply all bt 15" >"$T/$name.stacks" 2>&1 || true
      grep -E "^#|^Thread" "$T/$name.stacks" | head -60
    fi
    fail "probe $name still running ${secs} s after its end (stacks in $name.stacks)"
  fi
  wait "$pid" || fail "probe $name exit $?"
}
