#!/bin/sh
# The `ltp` client's exit statuses and messages when no daemon runs: 3 and "ltpd is not
# running"; bad usage is 2 before any connection is tried.
ltp=$1
sock=/tmp/ltp-cli-test-$$.sock
rm -f "$sock"
fail() { echo "FAIL: $*"; exit 1; }
expect() {  # expect STATUS PATTERN ARGS...
  want=$1 pattern=$2; shift 2
  out=$("$ltp" "$@" 2>&1); got=$?
  [ "$got" = "$want" ] || fail "ltp $* exited $got, wanted $want: $out"
  echo "$out" | grep -q -- "$pattern" || fail "ltp $*: no '$pattern' in: $out"
  echo "ok: ltp $* -> $got"
}
expect 3 "ltpd is not running (no control socket at $sock)" status --socket "$sock"
expect 3 "ltpd is not running" teach start --socket "$sock"
expect 2 "usage: ltp mode" mode fly --socket "$sock"
expect 2 "usage: ltp teach" teach --socket "$sock"
expect 2 "usage: ltp save" save --socket "$sock"
expect 2 "usage: ltp replay" replay --socket "$sock"
expect 2 "usage: ltp export" export onlyname --socket "$sock"
expect 2 "usage: ltp status" status --socket
# The default socket path comes from $LTPD_SOCKET.
LTPD_SOCKET=$sock
export LTPD_SOCKET
expect 3 "no control socket at $sock" list
echo "all exit statuses as documented"
