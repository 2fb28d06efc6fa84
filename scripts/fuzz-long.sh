#!/usr/bin/env bash
# Long fuzzing outside CI (issue 14): every libFuzzer target of tests/fuzz for RUNS executions
# (default 10^7) or SECONDS each (whichever ends first), one after another, from the host
# tree's fuzz build (build/host/fuzz: `cmake --build --preset host` builds it when clang and
# libFuzzer are installed). Prints one line per target: executions, seconds, executions per
# second, coverage, and whether it found anything (a crash leaves an artifact in
# build/host/fuzz/long-crash-*). docs/reliability.md has the figures of the last run.
#   scripts/fuzz-long.sh [RUNS] [SECONDS]
set -uo pipefail
cd "$(dirname "$0")/.."
runs=${1:-10000000}
seconds=${2:-86400}
dir=build/host/fuzz
[ -d "$dir" ] || { echo "no fuzz build in $dir (cmake --build --preset host with clang and libclang-rt installed)"; exit 2; }
# urdfdom's own leak on a refused URDF (tests/fuzz/lsan_urdfdom.supp says which).
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan_urdfdom.supp"
status=0
for t in "$dir"/fuzz_*; do
  [ -x "$t" ] || continue
  name=$(basename "$t")
  log=$(mktemp)
  "$t" -runs="$runs" -max_total_time="$seconds" -seed=1 -max_len=512 -print_final_stats=1 \
    -artifact_prefix="$dir/long-crash-$name-" > "$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}')
  secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | awk '{print $5}')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | awk '{print $2}')
  rate=$(awk -v e="${execs:-0}" -v s="${secs:-0}" 'BEGIN{printf "%.0f", (s > 0 ? e / s : 0)}')
  verdict=clean; [ $rc -eq 0 ] || { verdict="FOUND (exit $rc, see $log)"; status=1; }
  printf '%-32s execs %12s  seconds %6s  exec/s %8s  cov %5s  %s\n' "$name" "${execs:-?}" "${secs:-?}" "$rate" "${cov:-?}" "$verdict"
  [ $rc -eq 0 ] && rm -f "$log"
done
exit $status
