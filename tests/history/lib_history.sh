# Shell library of the fjm-history tests (sourced after tests/services/lib.sh, which sets T and fail).
# The caller sets HIST (fjm-history), DB (the database under test) and SHA (its sha256).

# rsql FILE SQL: a read-only query (a read-write sqlite3 could checkpoint a WAL into the file).
rsql() { sqlite3 -readonly -batch -noheader "$1" "$2"; }

# h ARGS...: runs fjm-history on $DB (stdout $T/out, stderr $T/err, exit code $RC) and checks
# that the file's bytes did not change.
h() {
  RC=0
  "$HIST" --db "$DB" "$@" >"$T/out" 2>"$T/err" || RC=$?
  [ "$(sha256sum "$DB" | cut -d' ' -f1)" = "$SHA" ] || fail "fjm-history $* changed $DB"
}
ok() { h "$@"; [ $RC -eq 0 ] || fail "fjm-history $*: exit $RC: $(cat "$T/err")"; }

# expect CODE PATTERN COMMAND...: the command exits CODE with one line on stderr that contains
# PATTERN, and writes nothing to stdout.
expect() {
  local code=$1 pat=$2; shift 2
  local rc=0
  "$@" >"$T/out" 2>"$T/err" || rc=$?
  [ $rc -eq "$code" ] || fail "$*: exit $rc, expected $code ($(cat "$T/err"))"
  [ "$(wc -l <"$T/err")" -eq 1 ] || fail "$*: stderr is not one line: $(cat "$T/err")"
  grep -qF -- "$pat" "$T/err" || fail "$*: '$(cat "$T/err")' does not say '$pat'"
  [ ! -s "$T/out" ] || fail "$*: wrote to stdout"
}
