#!/usr/bin/env bash
# The joint tick's instruction profile by source line (tools/tick-profile/tick_profile.py).
# Builds the Cortex-M4 joint benchmark once more with -g (build/cortex-m4-debuginfo), checks
# that its code is byte-identical to the release tree's (so the profile is of the measured
# code), runs it under QEMU with an execution trace and prints where the instructions go.
#   tools/tick-profile/tick-profile.sh [CASE]    (0: Kalman, still; see tick_profile.py)
set -euo pipefail
cd "$(dirname "$0")/../.."
release=build/host/cortex-m4/tests/firmware/portable/fwbench_joint_bench.elf
[ -f "$release" ] || { echo "tick-profile: build the host preset first ($release missing)"; exit 2; }
tree=build/cortex-m4-debuginfo
cmake -S . -B "$tree" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchain-arm-none-eabi-cortex-m4.cmake" \
  -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -g -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O2 -g -DNDEBUG" > /dev/null
ninja -C "$tree" fwbench_joint_bench > /dev/null
elf=$tree/tests/firmware/portable/fwbench_joint_bench.elf
if ! cmp -s <(arm-none-eabi-objcopy -O binary -j .text "$elf" /dev/stdout) \
            <(arm-none-eabi-objcopy -O binary -j .text "$release" /dev/stdout); then
  echo "tick-profile: the -g build's code differs from the release build's; the profile would not be of the measured code"
  exit 1
fi
trace=$(mktemp /tmp/tick-trace.XXXXXX)
trap 'rm -f "$trace"' EXIT
# The whole benchmark (about 20 s, a 1 GB trace): its six full-tick cases come first. The
# machine and semihosting flags are cmake/LtpTargetTests.cmake's LTP_QEMU_ARGS (keep them alike),
# plus the trace.
timeout 120 qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native,chardev=semihost -chardev stdio,id=semihost \
  -icount shift=0 -kernel "$elf" -d exec,nochain,in_asm -D "$trace" > /dev/null || true
/usr/bin/python3 tools/tick-profile/tick_profile.py "$trace" "$elf" --case "${1:-0}"
