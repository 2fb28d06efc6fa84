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
expect 2 "usage: ltp status \[--socket PATH\] \[--timeout S\]" status --timeout 0 --socket "$sock"
expect 2 "usage: ltp list" list --timeout soon --socket "$sock"
expect 2 "usage: ltp save" save demo --timeout 4000 --socket "$sock"
expect 2 "usage: ltp export" export demo out.csv --timeout
# A daemon that takes the request and never answers: --timeout bounds the wait, and a file
# request's message says that it may still finish. (python3: a socket that accepts and sleeps.)
if command -v python3 > /dev/null; then
  slow=/tmp/ltp-cli-slow-$$.sock
  rm -f "$slow"
  python3 -c "
import socket, sys, time
s = socket.socket(socket.AF_UNIX)
s.bind(sys.argv[1]); s.listen(4)
held = []
t = time.time()
s.settimeout(0.2)
while time.time() - t < 10:
    try: held.append(s.accept()[0])
    except socket.timeout: pass
" "$slow" &
  server=$!
  for i in 1 2 3 4 5 6 7 8 9 10; do [ -S "$slow" ] && break; sleep 0.1; done
  expect 3 "ltpd did not answer within 300 ms" status --timeout 0.3 --socket "$slow"
  out=$("$ltp" status --timeout 0.3 --socket "$slow" 2>&1)
  echo "$out" | grep -q "may still finish" && fail "a status request's timeout talks of a file request: $out"
  expect 3 "the request may still finish in ltpd" save demo --timeout 0.3 --socket "$slow"
  kill $server 2> /dev/null
  rm -f "$slow"
else
  echo "skipped: the --timeout checks against a silent daemon need python3"
fi
# ltp identify: its own checks first (2), then the config (1), then the daemon (3).
models=$(dirname "$0")/../../../models
expect 0 "ltp identify friction --robot CONFIG" identify --help
expect 2 "--robot CONFIG is required" identify friction --joint 2 --range-deg -50,-20
expect 2 "--range-deg MIN,MAX is required" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joint 2
expect 2 "MIN < MAX" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joint 2 --range-deg -20,-50
expect 2 "unknown option '--joint-list'" identify friction --joint-list 2
expect 2 "has 7 joints" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joint 9 --range-deg -50,-20
expect 1 "no-such.yaml" identify friction --robot /nonexistent/no-such.yaml --joint 2 --range-deg -50,-20
expect 2 "--joints needs --around-deg" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joints 1,3
expect 2 "names joint 3 twice" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joints 3,3 --around-deg 10
expect 2 "not --joint or --range-deg" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joints 1 --joint 2 --around-deg 10
expect 2 "goes with --joints" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joint 1 --range-deg 1,2 --around-deg 10
expect 2 "joint 8: yumi_arm has 7 joints" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joints 1,8 --around-deg 10
expect 2 "--robot CONFIG is required" identify gravity
expect 0 "ltp identify gravity --robot CONFIG" identify gravity --help
expect 2 "--postures wants 2..64" identify gravity --robot "$models/yumi_arm/yumi_arm.yaml" --postures 1
expect 3 "ltpd is not running" identify gravity --robot "$models/yumi_arm/yumi_arm.yaml" --socket "$sock"
expect 3 "ltpd is not running" identify friction --robot "$models/yumi_arm/yumi_arm.yaml" --joint 2 --range-deg -50,-20 --socket "$sock"
# The default socket path comes from $LTPD_SOCKET.
LTPD_SOCKET=$sock
export LTPD_SOCKET
expect 3 "no control socket at $sock" list
echo "all exit statuses as documented"
