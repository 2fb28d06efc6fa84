#!/usr/bin/env bash
# The README's test command: installs what is missing, builds every configuration and runs
# every test.
#   1. host preset:  optimised host build; ctest runs the host tests and, through the nested
#                    Cortex-M4 tree, the firmware's tests under QEMU (bit-identity against the
#                    host build, instruction-count benchmarks, forbidden-symbol rule)
#   2. asan preset:  the host tests again under AddressSanitizer + UndefinedBehaviorSanitizer
#   The Cortex-M4 configuration (toolchain cmake/toolchain-arm-none-eabi-cortex-m4.cmake,
#   Release) is built once, as the host tree's nested tree build/host/cortex-m4; the standalone
#   `cortex-m4` preset configures the same tree for users and is not built again here.
# Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup-deps.sh

step() { printf '\n==== %s\n' "$*"; }
t0=$(date +%s)
elapsed() { echo "$(( $(date +%s) - t0 )) s"; }

# ccache (CMakeLists.txt): paths relative to this clone, so that any clone of the same sources
# shares the cache; the cache itself stays where ccache keeps it ($CCACHE_DIR or ~/.cache).
export CCACHE_BASEDIR="$PWD"
export CCACHE_NOHASHDIR=true
if command -v ccache > /dev/null; then ccache --zero-stats > /dev/null; fi

step "host: configure and build"
cmake --preset host >/dev/null
cmake --build --preset host
step "host: tests (including Cortex-M4 target tests under QEMU) [$(elapsed)]"
ctest --preset host
step "what ran on the Cortex-M4 under QEMU (from the ctest log)"
grep -hE '^(PLATFORM cortex|BENCH|bit-identical|deterministic|.*firmware image\(s\) checked|check detected)' \
  build/host/Testing/Temporary/LastTest.log | uniq || true

step "asan: configure and build [$(elapsed)]"
cmake --preset asan >/dev/null
cmake --build --preset asan
step "asan: tests [$(elapsed)]"
ctest --preset asan

step "cortex-m4: image sizes (nested tree build/host/cortex-m4)"
find build/host/cortex-m4 -name '*.size.txt' -print0 | sort -z | xargs -0 -r tail -n +1 | grep -v '^$' || true

if command -v ccache > /dev/null; then step "ccache"; ccache --show-stats | grep -Ei "hits|misses|cache size" || true; fi
step "all configurations built and all tests passed [$(elapsed)]"
