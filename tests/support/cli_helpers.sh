# Shell helpers of the command-line tests (sourced; bash): `fail MESSAGE` and
# `refuses REGEX COMMAND...`, which runs a command that must fail, within REFUSE_TIMEOUT seconds
# (default 60), with a message matching REGEX on stderr (its output goes to out.txt, err.txt).
fail() { echo "FAIL: $*" >&2; exit 1; }
refuses() {
  local regex=$1
  shift
  set +e
  timeout "${REFUSE_TIMEOUT:-60}" "$@" > out.txt 2> err.txt
  local rc=$?
  set -e
  [[ $rc -ne 124 ]] || fail "hung: $*"
  [[ $rc -ne 0 ]] || fail "should have failed: $*"
  grep -Eq -- "$regex" err.txt || { cat err.txt; fail "expected /$regex/ from: $*"; }
}
