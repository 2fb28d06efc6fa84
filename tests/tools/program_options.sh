#!/bin/sh
# Every program answers the same arguments alike (issue 14): --help and -h print usage on
# stdout and exit 0, --version prints "<program> <version>" and exits 0, an unknown option
# names itself on stderr and exits 2.
# usage: program_options.sh VERSION PROGRAM...
set -u
version=$1; shift
fails=0
check() {  # check PROGRAM ARG WANT_STATUS STREAM PATTERN
  out=$("$1" "$2" 2>/dev/null); err=$("$1" "$2" 2>&1 >/dev/null); "$1" "$2" >/dev/null 2>&1; got=$?
  text=$out; [ "$4" = err ] && text=$err
  if [ "$got" != "$3" ] || ! printf '%s' "$text" | grep -q -- "$5"; then
    echo "FAIL: $(basename "$1") $2: exit $got (wanted $3), $4 was: $(printf '%s' "$text" | head -n 2)"; fails=$((fails + 1))
  fi
}
for p in "$@"; do
  name=$(basename "$p")
  check "$p" --help 0 out "usage: $name"
  check "$p" -h 0 out "usage: $name"
  check "$p" --version 0 out "^$name $version\$"
  check "$p" --no-such-option 2 err "no-such-option"
done
[ "$fails" = 0 ] && echo "$# programs: --help, -h, --version and an unknown option alike"
exit "$fails"
