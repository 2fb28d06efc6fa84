#!/bin/sh
# `ltp demo info|check|export FILE` offline (issue 14): a whole recording checks out and exports
# as the user; one with a damaged record in the middle is still read past the damage, `check`
# fails naming it, `info` and `export` say what was lost.
# usage: demo_cli.sh LTP LTP_SIM
set -u
ltp=$1; sim=$2
dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$sim" run demo --duration 1 --no-plot --no-progress --out "$dir" > /dev/null 2>&1 || fail "ltp-sim did not record"
f=$dir/demo.ltpdemo
[ -f "$f" ] || fail "no recording"
"$ltp" demo check "$f" > "$dir/out" 2>&1 || fail "a whole file did not check: $(cat "$dir/out")"
"$ltp" demo info "$f" > "$dir/info" || fail "info failed"
grep -q '^damage none$' "$dir/info" || fail "info on a whole file: $(cat "$dir/info")"
samples=$(awk '/^samples/{print $2}' "$dir/info")
"$ltp" demo export "$f" "$dir/a.csv" > /dev/null || fail "export failed"
[ "$(($(wc -l < "$dir/a.csv") - 1))" = "$samples" ] || fail "export wrote $(wc -l < "$dir/a.csv") lines for $samples samples"
"$ltp" demo export "$f" "$dir/a.csv" > /dev/null 2>&1 && fail "export replaced a file without --overwrite"
"$ltp" demo export "$f" "$dir/a.csv" --overwrite > /dev/null || fail "export --overwrite failed"
# One byte flipped in the middle record.
size=$(wc -c < "$f")
mid=$(( (size - 64) / 2 + 64 ))
printf '\377' | dd of="$f" bs=1 seek=$mid conv=notrunc 2> /dev/null
"$ltp" demo check "$f" > "$dir/out" 2>&1 && fail "a damaged file checked"
grep -q "damaged: 1 records" "$dir/out" || fail "check did not say what was lost: $(cat "$dir/out")"
"$ltp" demo info "$f" > "$dir/info2" || fail "info on a damaged file failed"
after=$(awk '/^samples/{print $2}' "$dir/info2")
[ "$after" = $((samples - 1)) ] || fail "damaged file: $after samples read, wanted $((samples - 1))"
"$ltp" demo export "$f" "$dir/b.csv" > /dev/null 2> "$dir/err" || fail "export of a damaged file failed"
grep -q "warning: the file is damaged" "$dir/err" || fail "export did not warn: $(cat "$dir/err")"
"$ltp" demo info "$dir/none.ltpdemo" > /dev/null 2>&1; [ $? = 1 ] || fail "a missing file did not exit 1"
"$ltp" demo frobnicate "$f" > /dev/null 2>&1; [ $? = 2 ] || fail "a bad verb did not exit 2"
echo "ltp demo: $samples samples; one flipped byte lost 1 record, the rest read, check failed, export warned"
